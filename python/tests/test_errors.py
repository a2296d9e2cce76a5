"""Bad input of every kind raises its typed exception with a clear message; outcomes are
values, not exceptions."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import forceflow as ff
from conftest import DATA, HANDS


def test_status_codes_are_the_documented_ones() -> None:
    # docs/python.md's table, written once in Rust.
    assert ff.STATUS == {"ok": 0, "outside": 1, "penetration": 2, "infeasible": 3, "unbounded": 4,
                         "undetermined": 5, "error": 6}


def test_hierarchy() -> None:
    for e in (ff.InvalidInputError, ff.UrdfError, ff.MeshError, ff.PenetrationError, ff.TooLargeError,
              ff.NumericalError, ff.InternalError):
        assert issubclass(e, ff.ForceflowError)
    assert issubclass(ff.UrdfError, ValueError) and issubclass(ff.InvalidInputError, ValueError)


def test_urdf_errors(tmp_path: Path) -> None:
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/><joint name='j' type='revolute'>")
    with pytest.raises(ff.UrdfError, match="URDF"):
        ff.Hand.from_urdf(str(bad))
    xacro = tmp_path / "x.urdf"
    xacro.write_text("<robot name='x' xmlns:xacro='http://ros.org/wiki/xacro'><xacro:macro name='m'/></robot>")
    with pytest.raises(ff.UrdfError, match="xacro"):
        ff.Hand.from_urdf(str(xacro))
    # I/O errors are OSError subclasses: a missing file is a FileNotFoundError.
    with pytest.raises(FileNotFoundError, match="I/O"):
        ff.Hand.from_urdf(str(tmp_path / "missing.urdf"))
    with pytest.raises(ff.MissingFileError, match="missing.urdf"):
        ff.Hand.from_urdf(str(tmp_path / "missing.urdf"))
    assert issubclass(ff.FileError, OSError) and issubclass(ff.MissingFileError, ff.ForceflowError)
    with pytest.raises(ff.FileError):
        ff.Hand.from_urdf(str(tmp_path))
    with pytest.raises(ff.UrdfError, match="palm"):
        ff.Hand.from_urdf(str(HANDS / "bh8_class.urdf"), palm="no_such_link")
    with pytest.raises(ff.InvalidInputError):
        ff.Hand.from_urdf(str(HANDS / "bh8_class.urdf"), palm_normal=(0.0, 0.0, 0.0))


def test_packages_resolve_through_the_map(tmp_path: Path) -> None:
    # A mesh of package "left": not beside the URDF (no map: package:// is stripped), found
    # with packages={"left": dir}; a package missing from the map is a MeshError.
    left = tmp_path / "left"
    left.mkdir()
    (left / "tri.stl").write_text(
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0.01 0 0\nvertex 0 0.01 0\n"
        "endloop\nendfacet\nendsolid t\n")
    urdf = tmp_path / "hand" / "hand.urdf"
    urdf.parent.mkdir()
    urdf.write_text(
        "<robot name='r'><link name='palm'/><link name='a'/>"
        "<link name='b'><collision><origin xyz='0 0 -0.05'/><geometry>"
        "<mesh filename='package://left/tri.stl'/></geometry></collision></link>"
        "<joint name='j0' type='revolute'><parent link='palm'/><child link='a'/><axis xyz='0 1 0'/>"
        "<limit lower='0' upper='1' effort='1' velocity='1'/></joint>"
        "<joint name='j1' type='revolute'><parent link='a'/><child link='b'/><origin xyz='0 0 -0.1'/>"
        "<axis xyz='0 1 0'/><limit lower='0' upper='1' effort='1' velocity='1'/></joint></robot>")
    with pytest.raises(FileNotFoundError):
        ff.Hand.from_urdf(str(urdf))
    hand = ff.Hand.from_urdf(str(urdf), packages={"left": str(left)})
    assert hand.actuator_names == ["j0", "j1"]
    with pytest.raises(ff.MeshError, match="package map"):
        ff.Hand.from_urdf(str(urdf), packages={"right": str(left)})


def test_mesh_errors(tmp_path: Path) -> None:
    with pytest.raises(ff.MeshError):
        ff.Object.mesh(str(tmp_path / "missing.stl"))
    with pytest.raises(FileNotFoundError):
        ff.Object.mesh(str(tmp_path / "missing.stl"))
    junk = tmp_path / "junk.stl"
    junk.write_bytes(b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n")
    with pytest.raises(ff.ForceflowError):
        ff.Object.mesh(str(junk))
    with pytest.raises(ff.InvalidInputError, match="indexes past"):
        ff.Object.mesh(np.eye(3), np.array([[0, 1, 5]]))
    with pytest.raises(ff.InvalidInputError, match="3 columns"):
        ff.Object.mesh(np.zeros((4, 2)), np.array([[0, 1, 2]]))
    # A tetrahedron from arrays is a solid.
    v = np.array([[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]], dtype=float)
    t = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    assert ff.Object.mesh(v, t).bounding_radius == pytest.approx(0.1)


def test_shape_and_pose_errors() -> None:
    for make in (lambda: ff.Object.sphere(-1.0), lambda: ff.Object.sphere(float("nan")),
                 lambda: ff.Object.tsuzumi(-0.1), lambda: ff.Object.cylinder(0.1, -1.0),
                 lambda: ff.Object.sphere(0.1, position=(float("inf"), 0, 0)),
                 lambda: ff.Object.sphere(0.1, weight=(float("nan"), 0, 0))):
        with pytest.raises(ff.InvalidInputError):
            make()


def test_posture_and_phi_errors() -> None:
    hand = ff.Hand.paper()
    obj = ff.Object.sphere(0.2, position=(0.0, 0.0, -0.25))
    p = ff.envelop(hand, obj)
    assert isinstance(p, ff.Posture) and bool(p)
    with pytest.raises(ff.InvalidInputError, match="expected 6, got 2"):
        ff.posture_at(hand, obj, [0.1, 0.2])
    with pytest.raises(ff.InvalidInputError, match="not finite"):
        ff.posture_at(hand, obj, [np.nan] * 6)
    # Joint names are the library's (NamedHand::actuator_angles): a UrdfError naming the joint.
    with pytest.raises(ff.UrdfError, match='"nope" is not a movable joint'):
        ff.posture_at(hand, obj, {"nope": 0.0})
    with pytest.raises(ff.UrdfError, match='joint "f0_j1" is missing'):
        ff.posture_at(hand, obj, {"f0_j0": 0.0})
    with pytest.raises(ff.PenetrationError, match="penetrates"):
        ff.posture_at(hand, obj, p.angles + 0.3)
    with pytest.raises(ff.PenetrationError, match="crosses the palm"):
        ff.posture_at(hand, ff.Object.sphere(0.05, position=(0.0, 0.0, -0.02)), [0.0] * 6)
    with pytest.raises(ff.InvalidInputError, match="one per actuator"):
        ff.Phi(p, [0.5, 0.1])
    with pytest.raises(ff.InvalidInputError, match="cone"):
        ff.Phi(p, ff.paper_torques(), cone="round")
    with pytest.raises(ff.InvalidInputError, match="edges"):
        ff.Phi(p, ff.paper_torques(), edges=2)
    phi = ff.Phi(p, ff.paper_torques())
    with pytest.raises(ff.InvalidInputError, match=r"\(k, 6\)"):
        phi.support(np.zeros((2, 3)))
    with pytest.raises(ff.InvalidInputError, match="axes"):
        ff.sliding_test(phi, axes="w")
    with pytest.raises(ff.InvalidInputError, match="Phi"):
        ff.sliding_test([1, 2])  # type: ignore[list-item]


def test_snapshot_and_tool_errors() -> None:
    with pytest.raises(ff.InvalidInputError, match="JSON"):
        ff.phi_extremes("{not json")
    with pytest.raises(ff.InvalidInputError, match="axes"):
        ff.project((DATA / "paper_sphere.json").read_text(), axes="fx,qq")
    with pytest.raises(ff.TooLargeError):
        ff.phi_extremes(" " * ((64 << 20) + 1))
    with pytest.raises(ff.InvalidInputError, match="plane"):
        ff.force_flow(ff.Hand.paper(), ff.Object.sphere(0.2), plane="xw", torques=ff.paper_torques())
    with pytest.raises(ff.InvalidInputError, match="torques"):
        ff.force_flow(ff.Hand.paper(), ff.Object.sphere(0.2))
    with pytest.raises(ff.InvalidInputError, match="four numbers"):
        ff.force_flow(ff.Hand.paper(), ff.Object.sphere(0.2), range=(0.0, 1.0), torques=ff.paper_torques())
    with pytest.raises(ff.ForceflowError, match="grid"):
        ff.force_flow(ff.Hand.paper(), ff.Object.sphere(0.2), n=100000, torques=ff.paper_torques())
    with pytest.raises(ff.InvalidInputError, match="fig12"):
        ff.paper_figure("fig99")


def test_outcomes_are_values() -> None:
    hand = ff.Hand.paper()
    out = ff.envelop(hand, ff.Object.sphere(0.2, position=(0.5, 0.0, -0.25)))
    assert isinstance(out, ff.Outside) and not out
    assert out.code in ("cannot_reach", "joint_limit", "penetrates", "reaches_palm")
    assert out.reason.startswith(out.code)
    snap = (DATA / "infeasible.json").read_text()
    assert ff.phi_extremes(snap)["status"] == "infeasible"
    r = ff.sliding_test(ff.Phi.from_snapshot(snap))
    assert r["status_names"] == ["infeasible"] * 3
    assert np.isnan(r["min_min"]).all() and (r["slides"] == 0).all()
