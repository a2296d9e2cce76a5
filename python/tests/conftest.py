"""Shared fixtures: the repository, and the Rust crate's command-line tools as references."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path
from typing import Any, Optional

import pytest

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "examples" / "data"
HANDS = DATA / "hands"


def _tools_dir() -> Path:
    d = os.environ.get("FORCEFLOW_EXAMPLES")
    if d:
        return Path(d)
    return REPO / "target" / "debug" / "examples"


def tool(name: str, *args: str, stdin: Optional[str] = None) -> subprocess.CompletedProcess[str]:
    """Runs the Rust example `name` (built by the README's test command's `cargo test`, or
    here on demand) and returns the finished process."""
    exe = _tools_dir() / name
    if not exe.exists():
        subprocess.run(
            ["cargo", "build", "--quiet", "--example", name],
            cwd=REPO,
            check=True,
        )
        exe = REPO / "target" / "debug" / "examples" / name
    return subprocess.run(
        [str(exe), *args], input=stdin, capture_output=True, text=True, cwd=REPO, check=False
    )


def tool_json(name: str, *args: str, stdin: Optional[str] = None) -> Any:
    out = tool(name, *args, stdin=stdin)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


def mujoco_collision_check(hand: Any, model: Any, palm: str, atol: float = 1e-9) -> int:
    """Compares `hand.collision_parts()` (zero joint angles, hand frame) with MuJoCo's own
    placement of the hand's collision geoms (`mj_kinematics` at zero hand angles: `geom_xpos`,
    `geom_xmat`, `geom_size`, mesh vertices), in the palm body's frame; returns the number of
    geoms compared. A geom is the hand's when its body is the palm or below it and MuJoCo would
    collide it with an object of contype = conaffinity = 1."""
    import mujoco
    import numpy as np

    data = mujoco.MjData(model)
    data.qpos[:] = model.qpos0
    pid = model.body(palm).id
    names = {n for f in hand.finger_joint_names for n in f}
    for n in names:
        data.qpos[model.joint(n).qposadr[0]] = 0.0
    mujoco.mj_kinematics(model, data)
    rot, x0 = data.xmat[pid].reshape(3, 3), data.xpos[pid]

    def in_hand(b: int) -> bool:
        while b > 0:
            if b == pid:
                return True
            b = int(model.body_parentid[b])
        return False

    ours = hand.collision_parts()
    compared = 0
    for g in range(model.ngeom):
        if not in_hand(int(model.geom_bodyid[g])):
            continue
        if not (int(model.geom_contype[g]) & 1 or int(model.geom_conaffinity[g]) & 1):
            continue
        kind = int(model.geom_type[g])
        pos = rot.T @ (data.geom_xpos[g] - x0)
        mat = rot.T @ data.geom_xmat[g].reshape(3, 3)
        size = model.geom_size[g]
        label = model.geom(g).name or f"geom {g}"
        if kind == 7:  # mesh
            adr, num = model.mesh_vertadr[model.geom_dataid[g]], model.mesh_vertnum[model.geom_dataid[g]]
            theirs = (mat @ model.mesh_vert[adr : adr + num].T).T + pos
            best = None
            for _, _, k, pose, _, verts in ours:
                if k not in ("mesh", "hull") or not verts:
                    continue
                p = np.array(pose)
                mine = (p[:3, :3] @ np.array(verts).T).T + p[:3, 3]
                d1 = max(np.min(np.linalg.norm(mine - v, axis=1)) for v in theirs)
                d2 = max(np.min(np.linalg.norm(theirs - v, axis=1)) for v in mine)
                d = max(d1, d2)
                best = d if best is None else min(best, d)
            assert best is not None and best <= atol, f"{label}: mesh off by {best}"
        elif kind in (3, 5):  # capsule, cylinder
            name = "capsule" if kind == 3 else "cylinder"
            ends = [pos + mat[:, 2] * size[1], pos - mat[:, 2] * size[1]]
            ok = False
            for _, _, k, pose, sz, verts in ours:
                p = np.array(pose)
                if k == name and abs(sz[0] - size[0]) <= atol and abs(sz[1] - size[1]) <= atol:
                    mine = [p[:3, 3] + p[:3, 2] * sz[1], p[:3, 3] - p[:3, 2] * sz[1]]
                elif k == "capsule_link" and name == "capsule" and abs(sz[0] - size[0]) <= atol:
                    mine = [np.array(verts[0]), np.array(verts[1])]
                else:
                    continue
                same = max(np.linalg.norm(mine[0] - ends[0]), np.linalg.norm(mine[1] - ends[1]))
                swapped = max(np.linalg.norm(mine[0] - ends[1]), np.linalg.norm(mine[1] - ends[0]))
                ok = ok or min(same, swapped) <= atol
            assert ok, f"{label}: no {name} of ours at {ends}"
        elif kind in (2, 6):  # sphere, box
            name = "sphere" if kind == 2 else "box"
            n = 1 if kind == 2 else 3
            ok = False
            for _, _, k, pose, sz, _ in ours:
                p = np.array(pose)
                if k != name or np.linalg.norm(p[:3, 3] - pos) > atol:
                    continue
                if np.max(np.abs(np.array(sz[:n]) - size[:n])) > atol:
                    continue
                ok = ok or kind == 2 or np.max(np.abs(p[:3, :3] - mat)) <= atol
            assert ok, f"{label}: no {name} of ours at {pos}"
        else:
            raise AssertionError(f"{label}: geom type {kind} in the hand")
        compared += 1
    return compared
