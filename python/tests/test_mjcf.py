"""MJCF hands against MuJoCo itself: the joints forceflow reads from each test file, placed at
random angles, are MuJoCo's own (mj_kinematics' joint anchors and axes) to 1e-9."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import forceflow as ff
from conftest import REPO, mujoco_collision_check

mujoco = pytest.importorskip("mujoco")

FILES = {
    "paper_hand.xml": [f"f{i}_j{k}" for i in range(3) for k in range(2)],
    "orientations.xml": ["ja", "jb", "jc", "jd", "je"],
    "included.xml": [f"f{i}_j{k}" for i in range(3) for k in range(2)],
    "tendons.xml": ["a_j0", "a_j1", "b_j0", "b_j1"],
    "universal.xml": ["u_j3", "u_j2", "u_j1"],
    "mesh_hand.xml": ["m_j0", "m_j1"],
    "frames.xml": [f"f{i}_j{k}" for i in range(3) for k in range(2)],
    "bh8_class.xml": ["j11", "j12", "j13", "j21", "j22", "j23", "j32", "j33"],
}


@pytest.mark.parametrize("name", sorted(FILES))
def test_joints_match_mujoco_kinematics(name: str) -> None:
    path = str(REPO / "tests/data/mjcf" / name)
    hand = ff.Hand.from_mjcf(path)
    model = mujoco.MjModel.from_xml_path(path)
    data = mujoco.MjData(model)
    rng = np.random.default_rng(1)
    far = ff.Object.sphere(0.01, position=(50.0, 50.0, 50.0))
    names = [n for f in hand.finger_joint_names for n in f]
    assert names == FILES[name]
    # Angles within each joint's range as forceflow reads it (a one-joint tendon narrows it).
    limits = {n: lim for f, fl in zip(hand.finger_joint_names, hand.joint_limits) for n, lim in zip(f, fl)}
    # Joint couplings (<equality><joint>): the follower at c0 + c1 q_leader, in MuJoCo too.
    follows = {
        model.joint(int(model.eq_obj1id[e])).name: (model.joint(int(model.eq_obj2id[e])).name, *model.eq_data[e][:2])
        for e in range(model.neq)
        if int(model.eq_type[e]) == 2
    }
    for _ in range(5):
        q = {n: float(rng.uniform(max(-0.7, limits[n][0]), min(1.4, limits[n][1]))) for n in names if n not in follows}
        full = dict(q)
        for n, (lead, c0, c1) in follows.items():
            full[n] = float(c0 + c1 * q[lead])
        data.qpos[:] = model.qpos0
        for n, v in full.items():
            data.qpos[model.joint(n).qposadr[0]] = v
        mujoco.mj_kinematics(model, data)
        post = ff.posture_at(hand, far, q)
        snap = json.loads(post.snapshot(np.zeros(len(hand.actuator_names))))
        mine = [j for f in snap["fingers"] for j in f["joints"]]
        for n, j in zip(names, mine):
            jid = model.joint(n).id
            np.testing.assert_allclose(j["origin"], data.xanchor[jid], rtol=0, atol=1e-9)
            axis = np.array(j["axis"]) / np.linalg.norm(j["axis"])
            np.testing.assert_allclose(axis, data.xaxis[jid], rtol=0, atol=1e-9)


def test_from_mjcf_reads_the_paper_hand_as_its_urdf() -> None:
    m = ff.Hand.from_mjcf(str(REPO / "tests/data/mjcf/paper_hand.xml"), palm_normal=(0, 0, -1))
    u = ff.Hand.from_urdf(str(REPO / "examples/data/hands/paper_hand.urdf"))
    assert m.actuator_names == u.actuator_names and m.finger_joint_names == u.finger_joint_names
    obj = ff.Object.tsuzumi(0.1, position=(0.02, 0.04, -0.22))
    pm, pu = ff.envelop(m, obj), ff.envelop(u, obj)
    assert isinstance(pm, ff.Posture) and isinstance(pu, ff.Posture)
    np.testing.assert_allclose(pm.angles, pu.angles, rtol=0, atol=1e-12)
    with pytest.raises(ff.UrdfError):
        ff.Hand.from_mjcf(str(REPO / "examples/data/hands/paper_hand.urdf"))


@pytest.mark.parametrize("name", sorted(FILES))
def test_collision_geometry_matches_mujoco(name: str) -> None:
    """Every collision geom of the hand where MuJoCo places it (mesh vertices included, after
    MuJoCo's own recentring of meshes), in the palm's frame, to 1e-9."""
    path = str(REPO / "tests/data/mjcf" / name)
    hand = ff.Hand.from_mjcf(path)
    n = mujoco_collision_check(hand, mujoco.MjModel.from_xml_path(path), "palm")
    assert n >= 2


def test_a_mesh_directory_that_climbs_needs_the_caller_s_leave(tmp_path: Path) -> None:
    # The mesh hand with its meshes one level up: refused by default, read when the caller
    # allows the parent directory (the Shadow's meshdir="../stls/hand" case).
    text = (REPO / "tests/data/mjcf/mesh_hand.xml").read_text().replace('meshdir="meshes"', 'meshdir="../meshes"')
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes/wedge.obj").write_text((REPO / "tests/data/mjcf/meshes/wedge.obj").read_text())
    (tmp_path / "hand").mkdir()
    (tmp_path / "hand/mesh_hand.xml").write_text(text)
    with pytest.raises(ff.UrdfError, match="leaves the directory"):
        ff.Hand.from_mjcf(str(tmp_path / "hand/mesh_hand.xml"))
    hand = ff.Hand.from_mjcf(str(tmp_path / "hand/mesh_hand.xml"), mesh_dir=str(tmp_path))
    assert len(hand.finger_joint_names) == 1


@pytest.mark.parametrize("name", ["actuators.xml", "tendons.xml", "bh8_class.xml", "paper_hand.xml"])
def test_actuator_gains_are_mujoco_s_moment_arms_by_virtual_work(name: str) -> None:
    """Each file actuator's moment arms, from MuJoCo's actuator lengths (linear in q for joint
    and fixed-tendon transmissions, so a unit difference is exact), summed over each of the
    hand's actuators by its ratios, give its gain on its own group and 0 on every other."""
    path = str(REPO / "tests/data/mjcf" / name)
    hand = ff.Hand.from_mjcf(path, palm_normal=(0, 0, -1))
    model = mujoco.MjModel.from_xml_path(path)
    data = mujoco.MjData(model)

    def lengths(q: np.ndarray) -> np.ndarray:
        data.qpos[:] = q
        mujoco.mj_forward(model, data)
        return data.actuator_length.copy()

    base = lengths(model.qpos0)
    moment = np.zeros((model.nu, model.nv))
    for j in range(model.njnt):
        q = model.qpos0.copy()
        q[model.jnt_qposadr[j]] += 1.0
        moment[:, model.jnt_dofadr[j]] = lengths(q) - base
    gains = hand.actuator_gains or [1.0] * len(hand.actuator_names)
    # The file's actuators that are the hand's, in the file's order, lead the command order.
    joint_of = {model.joint(j).name: int(model.jnt_dofadr[j]) for j in range(model.njnt)}
    in_hand = {n for f in hand.finger_joint_names for n in f}
    file_rows = [
        a
        for a in range(model.nu)
        if any(moment[a, joint_of[n]] != 0 for n in in_hand)
    ]
    assert len(file_rows) <= len(hand.actuator_names)
    for k, a in enumerate(file_rows):
        for b, (names, ratios) in enumerate(zip(hand.actuator_joint_names, hand.actuator_ratios)):
            generalized = sum(r * moment[a, joint_of[n]] for n, r in zip(names, ratios))
            want = gains[k] if b == k else 0.0
            assert generalized == pytest.approx(want, abs=1e-12), (model.actuator(a).name, names)
