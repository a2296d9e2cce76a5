"""The Shadow Dexterous Hand and the Adroit hand as Gymnasium-Robotics ships them (version
1.4.2, installed by python/run_tests.sh without its dependencies: only its asset files are
read), loaded unmodified: their includes, classes and tendons. Their joints at random angles
are MuJoCo's own (mj_kinematics, in the palm body's frame) to 1e-9, `Hand.from_mujoco` reads
the compiled model as `Hand.from_mjcf` reads the file, and the README's Shadow diagram is what
the diagram tool draws."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path
from typing import Dict, List

import numpy as np
import pytest

import forceflow as ff
from conftest import REPO, mujoco_collision_check, tool

mujoco = pytest.importorskip("mujoco")

SHADOW = "hand/reach.xml"
ADROIT = "adroit_hand/adroit_relocate.xml"
PALM = {SHADOW: "robot0:palm", ADROIT: "palm"}
NORMAL = (0.0, -1.0, 0.0)


def assets() -> Path:
    spec = importlib.util.find_spec("gymnasium_robotics")
    assert spec is not None and spec.submodule_search_locations, (
        "gymnasium-robotics is not installed (python/run_tests.sh installs it)"
    )
    return Path(list(spec.submodule_search_locations)[0]) / "envs" / "assets"


def joint_frames(hand: ff.Hand, q: Dict[str, float]) -> List[Dict[str, List[float]]]:
    far = ff.Object.sphere(0.01, position=(50.0, 50.0, 50.0))
    post = ff.posture_at(hand, far, q)
    snap = json.loads(post.snapshot(np.zeros(len(hand.actuator_names))))
    return [j for f in snap["fingers"] for j in f["joints"]]


@pytest.mark.parametrize("rel", [SHADOW, ADROIT])
def test_joints_match_mujoco_kinematics(rel: str) -> None:
    path = str(assets() / rel)
    hand = ff.Hand.from_mjcf(path, palm_normal=NORMAL)
    model = mujoco.MjModel.from_xml_path(path)
    data = mujoco.MjData(model)
    names = [n for f in hand.finger_joint_names for n in f]
    # Five fingers, 22 joints: the wrist's two (above the palm, and the palm's own) are not the
    # hand's.
    assert len(hand.finger_joint_names) == 5 and len(names) == 22
    assert not any(n.endswith("WRJ1") or n.endswith("WRJ0") for n in names)
    limits = {n: lim for f, fl in zip(hand.finger_joint_names, hand.joint_limits) for n, lim in zip(f, fl)}
    for n in names:
        lo, hi = model.jnt_range[model.joint(n).id]
        # The file's ranges (one-joint tendons of these files never bind inside them).
        assert limits[n] == pytest.approx((lo, hi), abs=1e-12), n
    palm = model.body(PALM[rel]).id
    rng = np.random.default_rng(7)
    for _ in range(5):
        q = {n: float(rng.uniform(*limits[n])) for n in names}
        data.qpos[:] = model.qpos0
        for n, v in q.items():
            data.qpos[model.joint(n).qposadr[0]] = v
        mujoco.mj_kinematics(model, data)
        rot = data.xmat[palm].reshape(3, 3)
        x0 = data.xpos[palm]
        for n, j in zip(names, joint_frames(hand, q)):
            jid = model.joint(n).id
            np.testing.assert_allclose(rot @ np.array(j["origin"]) + x0, data.xanchor[jid], rtol=0, atol=1e-9)
            axis = np.array(j["axis"]) / np.linalg.norm(j["axis"])
            np.testing.assert_allclose(rot @ axis, data.xaxis[jid], rtol=0, atol=1e-9)


@pytest.mark.parametrize("rel", [SHADOW, ADROIT])
def test_collision_geometry_matches_mujoco(rel: str) -> None:
    path = str(assets() / rel)
    hand = ff.Hand.from_mjcf(path, palm_normal=NORMAL)
    # Palm boxes, the link capsules and the thumb's tiny boxes: every collision geom of the hand.
    assert mujoco_collision_check(hand, mujoco.MjModel.from_xml_path(path), PALM[rel]) >= 18


def test_the_shadow_hand_s_actuators_and_tendons() -> None:
    hand = ff.Hand.from_mjcf(str(assets() / SHADOW), palm_normal=NORMAL)
    acts = hand.actuator_names
    # The file's 20 position actuators less the wrist's two, then the four distal joints no
    # actuator drives (each tied to its middle joint by a tendon).
    assert len(acts) == 22
    assert acts[:3] == ["robot0:FFJ3", "robot0:FFJ2", "robot0:FFJ1"]
    assert acts[-4:] == ["robot0:FFJ0", "robot0:MFJ0", "robot0:RFJ0", "robot0:LFJ0"]
    # The position servos' forceranges are the actuators' torque ranges; the passive joints
    # have none, so a synthesis needs its box given.
    ranges = hand.torque_ranges
    assert ranges[:3] == [(-0.9, 0.9), (-0.9, 0.9), (-0.7245, 0.7245)]
    assert ranges[-4:] == [None] * 4
    with pytest.raises(ff.InvalidInputError, match="torque range"):
        ff.synthesize(hand, ff.Object.sphere(0.05), [])
    # Only the coupling tendons can bind within the joints' ranges.
    assert hand.tendon_names == [f"robot0:T_{f}J1c" for f in ("FF", "MF", "RF", "LF")]


@pytest.mark.parametrize("rel", [SHADOW, ADROIT])
def test_from_mujoco_reads_the_compiled_model_as_the_file(rel: str) -> None:
    path = str(assets() / rel)
    a = ff.Hand.from_mjcf(path, palm_normal=NORMAL)
    b = ff.Hand.from_mujoco(mujoco.MjModel.from_xml_path(path), palm_normal=NORMAL)
    assert a.finger_joint_names == b.finger_joint_names
    assert a.actuator_names == b.actuator_names
    assert a.tendon_names == b.tendon_names
    np.testing.assert_allclose(np.concatenate(a.joint_limits), np.concatenate(b.joint_limits), rtol=0, atol=1e-12)
    rng = np.random.default_rng(3)
    names = [n for f in a.finger_joint_names for n in f]
    limits = {n: lim for f, fl in zip(a.finger_joint_names, a.joint_limits) for n, lim in zip(f, fl)}
    for _ in range(3):
        q = {n: float(rng.uniform(*limits[n])) for n in names}
        for ja, jb in zip(joint_frames(a, q), joint_frames(b, q)):
            np.testing.assert_allclose(ja["origin"], jb["origin"], rtol=0, atol=1e-12)
            np.testing.assert_allclose(ja["axis"], jb["axis"], rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    "name",
    [
        "paper_hand.xml",
        "included.xml",
        "tendons.xml",
        "universal.xml",
        "mesh_hand.xml",
        "bh8_class.xml",
        "frames.xml",
        "actuators.xml",
    ],
)
def test_from_mujoco_equals_from_mjcf_on_the_test_files(name: str) -> None:
    path = str(REPO / "tests/data/mjcf" / name)
    a = ff.Hand.from_mjcf(path, palm_normal=(0, 0, -1))
    b = ff.Hand.from_mujoco(mujoco.MjModel.from_xml_path(path), palm_normal=(0, 0, -1))
    assert (a.finger_joint_names, a.actuator_names, a.tendon_names) == (
        b.finger_joint_names,
        b.actuator_names,
        b.tendon_names,
    )
    np.testing.assert_allclose(np.concatenate(a.joint_limits), np.concatenate(b.joint_limits), rtol=0, atol=1e-12)
    assert a.actuator_joint_names == b.actuator_joint_names
    np.testing.assert_allclose(a.actuator_gains, b.actuator_gains, rtol=1e-15, atol=0)
    assert len(a.torque_ranges) == len(b.torque_ranges)
    for ra, rb in zip(a.torque_ranges, b.torque_ranges):
        assert (ra is None) == (rb is None)
        if ra is not None:
            np.testing.assert_allclose(ra, rb, rtol=1e-15, atol=0)


def test_the_readme_s_shadow_diagram_is_the_tool_s(tmp_path: Path) -> None:
    # The command of docs/hands.md ("The Shadow hand"), from the asset directory.
    svg = tmp_path / "shadow.svg"
    out = tmp_path / "shadow.json"
    args = (REPO / "docs/shadow_sphere.args").read_text().split()
    r = tool(
        "diagram",
        f"--hand={assets() / SHADOW}",
        *args,
        f"--svg={svg}",
        f"--out={out}",
    )
    assert r.returncode == 0, r.stderr
    assert svg.read_text() == (REPO / "docs/shadow_sphere.svg").read_text()
    counts = json.loads(out.read_text())["counts"]
    assert counts.get("flow", 0) > 100
