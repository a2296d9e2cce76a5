"""Every function of the package against the Rust crate's own output for the same case: the
command-line tools' JSON, the paper figures in docs/, and the shipped snapshots."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import forceflow as ff
from conftest import DATA, HANDS, REPO, tool, tool_json

BH8 = str(HANDS / "bh8_class.urdf")
PAPER_URDF = str(HANDS / "paper_hand.urdf")


def test_hand_names_match_the_grasp_listing() -> None:
    for path in (BH8, str(HANDS / "allegro_class.urdf"), PAPER_URDF):
        listing = tool_json("grasp", "--hand", path, "--list")
        hand = ff.Hand.from_urdf(path)
        assert hand.actuator_names == [a["names"][0] for a in listing["actuators"]]
        assert hand.actuator_joint_names == [a["names"] for a in listing["actuators"]]
        assert hand.finger_joint_names == [f["joints"] for f in listing["fingers"]]
        assert hand.coupled == listing["coupled"]


def test_paper_hand() -> None:
    hand = ff.Hand.paper()
    assert hand.actuator_names == ["f0_j0", "f0_j1", "f1_j0", "f1_j1", "f2_j0", "f2_j1"]
    assert hand.finger_joint_names == [["f0_j0", "f0_j1"], ["f1_j0", "f1_j1"], ["f2_j0", "f2_j1"]]
    np.testing.assert_array_equal(ff.paper_torques(), [0.5, 0.1] * 3)
    point, normal = hand.palm
    assert point == [0.0, 0.0, 0.0] and normal == [0.0, 0.0, -1.0]


@pytest.mark.parametrize(
    "spec,obj",
    [
        ("sphere:0.035", lambda p: ff.Object.sphere(0.035, position=p)),
        ("cylinder:0.03,0.12", lambda p: ff.Object.cylinder(0.03, 0.12, position=p)),
        ("mesh:tests/data/meshes/box_m.stl", lambda p: ff.Object.mesh(str(REPO / "tests/data/meshes/box_m.stl"), position=p)),
        ("mesh:tests/data/meshes/box_mm_y_up.dae",
         lambda p: ff.Object.mesh(str(REPO / "tests/data/meshes/box_mm_y_up.dae"), position=p)),
    ],
)
def test_envelop_snapshot_equals_the_grasp_tool(spec: str, obj: object) -> None:
    p_g = (0.0, 0.005, 0.11)
    args = ["--hand", BH8, "--object", spec, "--p-g=0,0.005,0.11", "--torques=0,0.3,0.3,0.3"]
    args += ["--angles=0,_,_,_", "--tip-contacts"]
    rust = tool_json("grasp", *args)
    hand = ff.Hand.from_urdf(BH8).with_held({ff.Hand.from_urdf(BH8).actuator_names[0]: 0.0})
    post = ff.envelop(hand, obj(p_g), tip_contacts=True)  # type: ignore[operator]
    if "outside" in rust:
        assert isinstance(post, ff.Outside) and post.reason == rust["outside"]
        return
    assert isinstance(post, ff.Posture)
    # The tool's posture block: every movable joint by name, one angle per actuator.
    posture = rust.pop("posture")
    bh8 = ff.Hand.from_urdf(BH8)
    assert posture["actuator_names"] == bh8.actuator_names
    assert sorted(posture["by_name"]) == sorted(n for a in bh8.actuator_joint_names for n in a)
    np.testing.assert_allclose(posture["actuator_angles"], post.angles, rtol=0, atol=1e-15)
    assert json.loads(post.snapshot([0, 0.3, 0.3, 0.3])) == rust


def test_posture_at_equals_the_grasp_tool() -> None:
    hand = ff.Hand.paper()
    obj = ff.Object.tsuzumi(0.1, position=(0.02, 0.04, -0.22))
    post = ff.envelop(hand, obj)
    assert isinstance(post, ff.Posture)
    q = post.angles
    angles = ",".join(repr(float(x)) for x in q)
    rust = tool_json(
        "grasp", "--hand", PAPER_URDF, "--object", "tsuzumi:0.1", "--p-g=0.02,0.04,-0.22",
        f"--angles={angles}", "--torques=0.5,0.1,0.5,0.1,0.5,0.1",
    )
    urdf_hand = ff.Hand.from_urdf(PAPER_URDF)
    at = ff.posture_at(urdf_hand, obj, q)
    # The posture block rebuilds the posture: the given angles, in actuator order and by name.
    posture = rust.pop("posture")
    assert posture["actuator_names"] == urdf_hand.actuator_names
    assert posture["actuator_angles"] == [float(x) for x in q]
    assert posture["by_name"] == dict(zip(urdf_hand.actuator_names, (float(x) for x in q)))
    assert posture["joint_angles"] == [[float(x) for x in q[2 * i : 2 * i + 2]] for i in range(3)]
    assert json.loads(at.snapshot(ff.paper_torques())) == rust
    # The same posture from a {joint name: angle} dict.
    named = ff.posture_at(urdf_hand, obj, dict(zip(urdf_hand.actuator_names, q.tolist())))
    assert named.snapshot(ff.paper_torques()) == at.snapshot(ff.paper_torques())
    np.testing.assert_allclose(at.angles, q, rtol=0, atol=1e-15)
    c = at.contacts
    assert c.dtype.names == ("finger", "link", "point", "normal")
    assert len(c) == at.contact_count == sum(len(f["contacts"]) for f in rust["fingers"])
    for f, finger in enumerate(rust["fingers"]):
        mine = c[c["finger"] == f]
        for row, contact in zip(mine, finger["contacts"]):
            assert row["link"] == contact["link"]
            np.testing.assert_allclose(row["point"], contact["point"], rtol=0, atol=1e-12)
            np.testing.assert_allclose(row["normal"], contact["normal"], rtol=0, atol=1e-12)


SNAPSHOTS = sorted(p.name for p in DATA.glob("*.json"))


@pytest.mark.parametrize("name", SNAPSHOTS)
def test_phi_extremes_equal_the_tool_on_the_shipped_snapshots(name: str) -> None:
    text = (DATA / name).read_text()
    out = tool("phi_extremes", stdin=text)
    if out.returncode == 2:
        with pytest.raises(ff.InvalidInputError):
            ff.phi_extremes(text)
        return
    rust = json.loads(out.stdout)
    assert ff.phi_extremes(text) == rust
    assert json.loads(ff.Phi.from_snapshot(text).extremes_json()) == rust
    assert ff.Phi.from_snapshot(text).extremes() == rust


@pytest.mark.parametrize("name", ["paper_sphere.json", "paper_tsuzumi.json", "palm_unbounded.json", "infeasible.json"])
def test_support_agrees_with_the_extremes(name: str) -> None:
    text = (DATA / name).read_text()
    ext = ff.phi_extremes(text)
    phi = ff.Phi.from_snapshot(text)
    dirs = np.vstack([np.eye(6), -np.eye(6)])
    values, status = phi.support(dirs), phi.support_status(dirs)
    if ext["status"] == "infeasible":
        assert np.isnan(values).all() and (status == ff.STATUS["infeasible"]).all()
        return
    highs = ext["force_max"] + ext["moment_max"]
    lows = ext["force_min"] + ext["moment_min"]
    for k in range(6):
        for v, s, ref, sign in ((values[k], status[k], highs[k], 1.0), (values[6 + k], status[6 + k], lows[k], -1.0)):
            if ref is None:
                assert math.isnan(v) and s == ff.STATUS["unbounded"]
            else:
                assert s == 0 and v == pytest.approx(sign * ref, rel=1e-9, abs=1e-12)


def test_projection_equals_the_tool() -> None:
    text = (DATA / "paper_sphere.json").read_text()
    for axes in ("fx,fz", "fx,fy,fz"):
        assert ff.project(text, axes) == tool_json("phi_projection", "--axes", axes, stdin=text)


FIG12 = ff.paper_figure("fig12")


def _fig12() -> dict:  # type: ignore[type-arg]
    return json.loads(FIG12.to_json())  # type: ignore[no-any-return]


def test_paper_figures_equal_docs() -> None:
    # docs/ holds the figures the README's main command writes; the package draws the same.
    assert FIG12.svg() == (REPO / "docs" / "fig12.svg").read_text()
    assert ff.paper_figure("fig8b").svg() == (REPO / "docs" / "fig8b.svg").read_text()
    counts = _fig12()["counts"]
    assert sum(counts.values()) == 1600 and FIG12.n == 40


def test_force_flow_reproduces_fig12_cell_for_cell() -> None:
    d = ff.force_flow(
        ff.Hand.paper(), ff.Object.tsuzumi(0.1), plane="xy", at=-0.22,
        range=(-0.10, 0.10, -0.15, 0.15), n=40, torques=ff.paper_torques(),
    )
    mine, ref = json.loads(d.to_json()), _fig12()
    assert mine["cells"] == ref["cells"] and mine["counts"] == ref["counts"]
    assert d.counts() == ref["counts"]
    assert "<svg" in d.svg() and d._repr_svg_() == d.svg()


def test_sliding_test_equals_the_figure_cells() -> None:
    hand, t = ff.Hand.paper(), ff.paper_torques()
    cells = _fig12()["cells"][::37]
    checked = 0
    for cell in cells:
        post = ff.envelop(hand, ff.Object.tsuzumi(0.1, position=cell["p_g"]))
        if cell["state"] == "outside":
            assert isinstance(post, ff.Outside) and post.reason == cell["reason"]
            continue
        assert isinstance(post, ff.Posture)
        r = ff.sliding_test(ff.Phi(post, t), axes="xyz")
        if cell["state"] == "no_equilibrium":
            assert list(r["status_names"]) == ["infeasible"] * 3
            continue
        assert cell["state"] == "flow"
        np.testing.assert_allclose(r["min_min"], cell["force_min"], rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(r["max_max"], cell["force_max"], rtol=1e-12, atol=1e-15)
        sym = {1: "+", -1: "-", 0: "o"}
        assert {"x": sym[int(r["slides"][0])], "y": sym[int(r["slides"][1])]} == cell["flow"]
        checked += 1
    assert checked >= 10


def test_diagram_equals_the_diagram_tool(tmp_path: object) -> None:
    svg = str(tmp_path) + "/d.svg"  # type: ignore[operator]
    rust = tool_json(
        "diagram", "--hand", PAPER_URDF, "--object", "tsuzumi:0.1", "--plane=xy", "--at=-0.22",
        "--range=-0.1,0.1,-0.15,0.15", "--n=12", "--torques=0.5,0.1,0.5,0.1,0.5,0.1", f"--svg={svg}",
        "--json",
    )
    d = ff.force_flow(
        ff.Hand.from_urdf(PAPER_URDF), ff.Object.tsuzumi(0.1), plane="xy", at=-0.22,
        range=[-0.1, 0.1, -0.15, 0.15], n=12, torques=[0.5, 0.1, 0.5, 0.1, 0.5, 0.1],
    )
    assert json.loads(d.to_json()) == rust
    assert d.svg() == open(svg).read()


def test_every_signature_shows_its_real_defaults() -> None:
    # help() and inspect show each default as it is (no Ellipsis standing in for a list or a
    # negative number), for every public function and method of the package.
    import inspect

    seen = 0
    for name in dir(ff):
        obj = getattr(ff, name)
        if name.startswith("_") or not callable(obj):
            continue
        targets = [(name, obj)]
        if inspect.isclass(obj):
            targets += [(f"{name}.{m}", getattr(obj, m)) for m in dir(obj)
                        if not m.startswith("_") and callable(getattr(obj, m))]
        for label, f in targets:
            try:
                sig = inspect.signature(f)
            except (TypeError, ValueError):
                continue
            seen += 1
            for p in sig.parameters.values():
                assert p.default is not Ellipsis, f"{label}({p.name})"
    assert seen > 20
    sig = inspect.signature(ff.force_flow)
    assert sig.parameters["at"].default == -0.22
    assert sig.parameters["range"].default == (-0.1, 0.1, -0.15, 0.15)
    assert inspect.signature(ff.Object.sphere).parameters["weight"].default == (0.0, 0.0, -1.0)
    # The defaults shown are the ones used.
    a = ff.Object.sphere(0.05)
    assert list(a.position) == [0.0, 0.0, 0.0] and list(a.weight) == [0.0, 0.0, -1.0]


def test_force_flow_refuses_a_reversed_range() -> None:
    with pytest.raises(ff.InvalidInputError, match="u0 < u1"):
        ff.force_flow(ff.Hand.paper(), ff.Object.tsuzumi(0.1), range=(0.1, -0.1, -0.15, 0.15), n=2,
                      torques=[0.5, 0.1, 0.5, 0.1, 0.5, 0.1])


ALLEGRO = str(HANDS / "allegro_class.urdf")
ALLEGRO_TORQUES = [0, 0.2, 0.1, 0.05] * 3 + [0, 0, 0.6, 0.05]


def _allegro_held() -> ff.Hand:
    hand = ff.Hand.from_urdf(ALLEGRO)
    names = hand.actuator_names
    return hand.with_held({names[0]: 0.0, names[4]: 0.0, names[8]: 0.0, names[12]: 1.3, names[13]: 0.4})


def test_joints_on_their_limits_match_the_grasp_tool_and_turn_off() -> None:
    args = ["--hand", ALLEGRO, "--object", "sphere:0.05", "--p-g=0.0804,0,-0.02", "--tip-contacts",
            "--angles=0,_,_,_,0,_,_,_,0,_,_,_,1.3,0.4,_,_",
            "--torques=" + ",".join(str(t) for t in ALLEGRO_TORQUES), "--mu=0.5"]
    rust = tool_json("grasp", *args)
    hand = _allegro_held()
    assert hand.limit_reactions and not hand.with_limit_reactions(False).limit_reactions
    obj = ff.Object.sphere(0.05, position=(0.0804, 0.0, -0.02))
    post = ff.envelop(hand, obj, tip_contacts=True)
    assert isinstance(post, ff.Posture)
    # The tip rule leaves the middle joints of the three fingers on their lower limits.
    assert post.at_limit == [(0, 2, "lower"), (1, 2, "lower"), (2, 2, "lower")]
    assert [(r["finger"], r["joint"], r["limit"]) for r in rust["at_limit"]] == post.at_limit
    rust.pop("posture")
    assert json.loads(post.snapshot(ALLEGRO_TORQUES, mu=0.5)) == rust
    # Off: the paper's model, in the tool and in Python alike.
    off = ff.envelop(hand.with_limit_reactions(False), obj, tip_contacts=True)
    assert isinstance(off, ff.Posture) and off.at_limit == []
    rust_off = tool_json("grasp", *args, "--no-limit-reactions")
    assert "at_limit" not in rust_off
    rust_off.pop("posture")
    assert json.loads(off.snapshot(ALLEGRO_TORQUES, mu=0.5)) == rust_off
    # The stops enlarge Phi: the extremes with them contain those without.
    on_ext = ff.phi_extremes(post.snapshot(ALLEGRO_TORQUES, mu=0.5))
    off_ext = ff.phi_extremes(off.snapshot(ALLEGRO_TORQUES, mu=0.5))
    assert on_ext != off_ext


def test_a_torque_box_diagram_equals_the_diagram_tool() -> None:
    rust = tool_json(
        "diagram", "--hand", PAPER_URDF, "--object", "tsuzumi:0.1", "--plane=xy", "--at=-0.22",
        "--range=-0.1,0.1,-0.15,0.15", "--n=10", "--torques=0.5,0.1,0.5,0.1,0.5,0.1",
        "--torque-tolerance=5%", "--json",
    )
    args = dict(plane="xy", at=-0.22, range=[-0.1, 0.1, -0.15, 0.15], n=10,
                torques=[0.5, 0.1, 0.5, 0.1, 0.5, 0.1])
    d = ff.force_flow(ff.Hand.from_urdf(PAPER_URDF), ff.Object.tsuzumi(0.1), torque_tolerance=0.05, **args)
    assert json.loads(d.to_json()) == rust
    # Per actuator in N m: 5 % of each torque is the same box.
    per = ff.force_flow(ff.Hand.from_urdf(PAPER_URDF), ff.Object.tsuzumi(0.1),
                        torque_tolerance=[0.025, 0.005] * 3, **args)
    for mine, theirs in zip(json.loads(per.to_json())["cells"], rust["cells"]):
        assert mine.get("flow") == theirs.get("flow") and mine["state"] == theirs["state"]
        for key in ("force_min", "force_max"):
            if key in theirs:
                np.testing.assert_allclose(mine[key], theirs[key], rtol=1e-12, atol=1e-12)
    with pytest.raises(ff.InvalidInputError):
        ff.force_flow(ff.Hand.from_urdf(PAPER_URDF), ff.Object.tsuzumi(0.1), torque_tolerance=[0.1], **args)


def test_score_grasps_under_a_torque_box_widens_every_extreme() -> None:
    hand = ff.Hand.paper()
    obj = ff.Object.tsuzumi(0.1)
    rows = [(0.02, 0.04), (0.0, 0.0), (-0.03, 0.08), (0.05, -0.06)]
    poses, angles = [], []
    for x, y in rows:
        post = ff.envelop(hand, ff.Object.tsuzumi(0.1, position=(x, y, -0.22)))
        assert isinstance(post, ff.Posture)
        poses.append([x, y, -0.22, 0, 0, 0])
        angles.append(post.angles)
    torques = np.tile(ff.paper_torques(), (len(rows), 1))
    base = ff.score_grasps(hand, [obj], np.zeros(len(rows), dtype=np.int64), poses, angles, torques)
    boxed = ff.score_grasps(hand, [obj], np.zeros(len(rows), dtype=np.int64), poses, angles, torques,
                            torque_tolerance=0.05)
    ok = (base["status"] == 0) & (boxed["status"] == 0)
    assert ok.sum() >= 3
    assert np.all(boxed["min_min"][ok] <= base["min_min"][ok] + 1e-12)
    assert np.all(boxed["max_max"][ok] >= base["max_max"][ok] - 1e-12)
    assert np.any(boxed["min_min"][ok] < base["min_min"][ok] - 1e-6)


def test_the_palm_box_refuses_a_sphere_inside_it() -> None:
    hand = _allegro_held()
    inside = ff.Object.sphere(0.05, position=(0.06, 0.0, -0.005))
    out = ff.envelop(hand, inside, tip_contacts=True)
    assert isinstance(out, ff.Outside) and out.code == "penetrates_palm"
    rust = tool_json("grasp", "--hand", ALLEGRO, "--object", "sphere:0.05", "--p-g=0.06,0,-0.005",
                     "--tip-contacts", "--angles=0,_,_,_,0,_,_,_,0,_,_,_,1.3,0.4,_,_",
                     "--torques=" + ",".join(str(t) for t in ALLEGRO_TORQUES))
    assert rust == {"outside": out.reason}
    # At given angles, in a batch: outside, and the reason names the palm.
    q = np.zeros((1, len(hand.actuator_names)))
    q[0, 12], q[0, 13] = 1.3, 0.4
    res = ff.score_grasps(hand, [ff.Object.sphere(0.05)], np.zeros(1, dtype=np.int64),
                          [[0.06, 0.0, -0.005, 0, 0, 0]], q, np.array([ALLEGRO_TORQUES]), errors=True)
    assert int(res["status"][0]) == ff.STATUS["outside"]
    assert "penetrates the palm" in res["errors"][0]


def pose_and_angle_gradients_checked(values, g: dict, at: tuple, q: np.ndarray, h: float,
                                     rel: float, floor: float) -> int:
    # The "pose" (position) and "angles" derivatives of sliding_test's output g at (at, q)
    # against central differences of values(position, angles) with step h, to rel * |fd| +
    # floor, at every differentiable axis with a verdict; returns how many axes were checked.
    checked = 0
    for k in range(3):
        if not g["differentiable"][k] or g["status"][k] != 0:
            continue
        for m in range(3):
            up, down = np.array(at), np.array(at)
            up[m] += h
            down[m] -= h
            a, b = values(tuple(up), q), values(tuple(down), q)
            for key in ("min_min", "max_max"):
                fd = (a[key][k] - b[key][k]) / (2 * h)
                assert abs(fd - g["d_" + key]["pose"][k, m]) <= rel * abs(fd) + floor, (key, k, m)
        for j in range(len(q)):
            up, down = q.copy(), q.copy()
            up[j] += h
            down[j] -= h
            a, b = values(at, up), values(at, down)
            for key in ("min_min", "max_max"):
                fd = (a[key][k] - b[key][k]) / (2 * h)
                assert abs(fd - g["d_" + key]["angles"][k, j]) <= rel * abs(fd) + floor, (key, k, j)
        checked += 1
    return checked


def test_sliding_test_gradients_match_central_differences() -> None:
    # The paper hand on the concave tsuzumi: d min_min / d tau and d max_max / d tau against
    # central differences of the same values, where they are differentiable.
    hand = ff.Hand.paper()
    post = ff.envelop(hand, ff.Object.tsuzumi(0.1, position=(0.02, 0.04, -0.22)))
    assert isinstance(post, ff.Posture)
    tau = ff.paper_torques()
    out = ff.sliding_test(ff.Phi(post, tau), "xyz", gradients=True)
    assert out["d_min_min"]["torques"].shape == (3, 6) and out["differentiable"].shape == (3,)
    checked = 0
    for k in range(3):
        if not out["differentiable"][k] or out["status"][k] != 0:
            continue
        for j in range(6):
            h = 1e-6
            up, down = tau.copy(), tau.copy()
            up[j] += h
            down[j] -= h
            a = ff.sliding_test(ff.Phi(post, up), "xyz")
            b = ff.sliding_test(ff.Phi(post, down), "xyz")
            for key in ("min_min", "max_max"):
                fd = (a[key][k] - b[key][k]) / (2 * h)
                assert abs(fd - out["d_" + key]["torques"][k, j]) <= 1e-5 * (1 + abs(fd)), (key, k, j)
        checked += 1
    assert checked >= 2
    # The friction derivative against central differences in mu (the default mu of Phi).
    mu = 0.5
    m = ff.sliding_test(ff.Phi(post, tau, mu=mu), "xyz", gradients=True)
    assert m["d_min_min"]["mu"].shape == (3,)
    checked = 0
    for k in range(3):
        if not m["differentiable"][k] or m["status"][k] != 0:
            continue
        h = 1e-6
        a = ff.sliding_test(ff.Phi(post, tau, mu=mu + h), "xyz")
        b = ff.sliding_test(ff.Phi(post, tau, mu=mu - h), "xyz")
        for key in ("min_min", "max_max"):
            fd = (a[key][k] - b[key][k]) / (2 * h)
            assert abs(fd - m["d_" + key]["mu"][k]) <= 1e-5 * (1 + abs(fd)), (key, k)
        checked += 1
    assert checked >= 2
    # A held actuator's column is zero.
    bh8 = ff.Hand.from_urdf(BH8).with_held({ff.Hand.from_urdf(BH8).actuator_names[0]: 0.0})
    p = ff.envelop(bh8, ff.Object.sphere(0.035, position=(0.0, 0.005, 0.11)), tip_contacts=True)
    assert isinstance(p, ff.Posture)
    g = ff.sliding_test(ff.Phi(p, [0.0, 0.3, 0.3, 0.3]), "yz", gradients=True)
    t = g["d_min_min"]["torques"]
    assert t.shape == (2, 4)
    assert np.all(t[:, 0] == 0.0)
    # Pose and angle derivatives at given angles (a sphere on the paper hand's capsule links),
    # against central differences of posture_at. The tsuzumi above came from envelop: its
    # "pose" is the closing's derivative (finite where differentiable), its "angles" NaN.
    ok = out["differentiable"] & (out["status"] == 0)
    assert np.all(np.isfinite(out["d_min_min"]["pose"][ok])) and np.all(np.isnan(out["d_min_min"]["angles"]))
    hand = ff.Hand.paper()
    at = (0.02, 0.04, -0.22)
    closed = ff.envelop(hand, ff.Object.sphere(0.2, position=at))
    assert isinstance(closed, ff.Posture)
    q = np.array(closed.angles)
    post = ff.posture_at(hand, ff.Object.sphere(0.2, position=at), q)
    g = ff.sliding_test(ff.Phi(post, tau), "xyz", gradients=True)
    assert g["d_min_min"]["pose"].shape == (3, 6) and g["d_max_max"]["angles"].shape == (3, 6)
    h = 1e-6

    def values(position: tuple, angles: np.ndarray) -> dict:
        p = ff.posture_at(hand, ff.Object.sphere(0.2, position=position), angles)
        return ff.sliding_test(ff.Phi(p, tau), "xyz")

    assert pose_and_angle_gradients_checked(values, g, at, q, h, 1e-6, 1e-9) >= 2
    # From envelop, "pose" is the closing's derivative (the angles following the object) and there
    # is no angle derivative.
    c = ff.sliding_test(ff.Phi(closed, tau), "xyz", gradients=True)
    assert np.all(np.isnan(c["d_min_min"]["angles"]))

    def closed_values(position: tuple) -> dict:
        p = ff.envelop(hand, ff.Object.sphere(0.2, position=position))
        assert isinstance(p, ff.Posture)
        return ff.sliding_test(ff.Phi(p, tau), "xyz")

    checked = 0
    for k in range(3):
        if not c["differentiable"][k] or c["status"][k] != 0:
            continue
        for m in range(3):
            up, down = np.array(at), np.array(at)
            up[m] += h
            down[m] -= h
            a, b = closed_values(tuple(up)), closed_values(tuple(down))
            for key in ("min_min", "max_max"):
                fd = (a[key][k] - b[key][k]) / (2 * h)
                assert abs(fd - c["d_" + key]["pose"][k, m]) <= 1e-6 * abs(fd) + 1e-9, (key, k, m)
        checked += 1
    assert checked >= 2


def test_exact_cone_pose_and_angle_gradients_match_central_differences() -> None:
    # The paper hand around a sphere at given angles with exact Coulomb cones: the pose and angle
    # derivatives come from the certificate path's optimal forces and duals; central differences
    # of the exact-cone values (Newton to 1e-13) at h = 4e-6 resolve them to about 1e-6.
    hand = ff.Hand.paper()
    tau = ff.paper_torques()
    at = (0.02, 0.04, -0.22)
    closed = ff.envelop(hand, ff.Object.sphere(0.2, position=at))
    assert isinstance(closed, ff.Posture)
    q = np.array(closed.angles)

    def values(position: tuple, angles: np.ndarray, gradients: bool = False) -> dict:
        p = ff.posture_at(hand, ff.Object.sphere(0.2, position=position), angles)
        return ff.sliding_test(ff.Phi(p, tau, cone="exact"), "xyz", gradients=gradients)

    g = values(at, q, gradients=True)
    h = 4e-6
    assert pose_and_angle_gradients_checked(values, g, at, q, h, 1e-5, 1e-8) >= 2


def test_robustness_equals_the_diagram_tool() -> None:
    rust = tool_json(
        "diagram", "--hand", PAPER_URDF, "--object", "tsuzumi:0.1", "--plane=xy", "--at=-0.22",
        "--range=-0.1,0.1,-0.15,0.15", "--n=6", "--torques=0.5,0.1,0.5,0.1,0.5,0.1",
        "--robustness", "--json",
    )
    d = ff.force_flow(ff.Hand.from_urdf(PAPER_URDF), ff.Object.tsuzumi(0.1), plane="xy", at=-0.22,
                      range=[-0.1, 0.1, -0.15, 0.15], n=6, torques=[0.5, 0.1, 0.5, 0.1, 0.5, 0.1],
                      robustness=True)
    mine = json.loads(d.to_json())
    assert mine == rust
    flows = [c for c in mine["cells"] if c["state"] == "flow"]
    assert flows and all(0.0 <= c["torque_robustness"] <= 1.0 for c in flows)
    with pytest.raises(ff.InvalidInputError):
        ff.force_flow(ff.Hand.from_urdf(PAPER_URDF), ff.Object.tsuzumi(0.1), n=4,
                      torques=[0.5, 0.1, 0.5, 0.1, 0.5, 0.1], robustness=True, torque_tolerance=0.05)


def test_score_grasps_gradients_match_central_differences() -> None:
    # Rows of the paper sphere at the closing's angles, a few placements; every derivative
    # column against central differences of score_grasps itself (steps 1e-6).
    hand = ff.Hand.paper()
    tau = ff.paper_torques()
    sphere = ff.Object.sphere(0.2)
    rows = []
    for at in ((0.02, 0.04, -0.22), (0.0, 0.0, -0.25), (0.03, 0.05, -0.26)):
        p = ff.envelop(hand, ff.Object.sphere(0.2, position=at))
        assert isinstance(p, ff.Posture)
        rows.append((at, np.array(p.angles)))
    poses = np.array([[*at, 0.0, 0.0, 0.0] for at, _ in rows])
    angles = np.array([q for _, q in rows])
    torques = np.tile(tau, (len(rows), 1))
    index = np.zeros(len(rows), dtype=np.int64)
    g = ff.score_grasps(hand, [sphere], index, poses, angles, torques, gradients=("torques", "pose", "angles"))
    assert g["d_min_min_d_torques"].shape == (3, 3, 6) and g["d_max_max_d_pose"].shape == (3, 3, 6)
    only = ff.score_grasps(hand, [sphere], index, poses, angles, torques, gradients=("pose",))
    assert "d_min_min_d_torques" not in only and "d_min_min_d_pose" in only
    with pytest.raises(ff.InvalidInputError):
        ff.score_grasps(hand, [sphere], index, poses, angles, torques, gradients=("velocity",))
    h = 1e-6
    checked = 0
    for name, array, width in (("torques", torques, 6), ("pose", poses, 3), ("angles", angles, 6)):
        for c in range(width):
            up, down = array.copy(), array.copy()
            up[:, c] += h
            down[:, c] -= h
            args = {"poses": poses, "angles": angles, "torques": torques}
            key = {"torques": "torques", "pose": "poses", "angles": "angles"}[name]
            a = ff.score_grasps(hand, [sphere], index, **{**args, key: up})
            b = ff.score_grasps(hand, [sphere], index, **{**args, key: down})
            for value in ("min_min", "max_max"):
                fd = (a[value] - b[value]) / (2 * h)
                mine = g[f"d_{value}_d_{name}"][:, :, c]
                ok = g["differentiable"] & (g["status"][:, None] == 0)
                assert np.all(np.abs(fd - mine)[ok] <= 1e-6 * np.abs(fd)[ok] + 1e-9), (name, c, value)
                checked += int(ok.sum())
    assert checked >= 100
