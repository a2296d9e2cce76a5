"""score_grasps against a loop of single calls (posture_at, Phi, sliding_test), bad rows as
codes in their rows, and the same result for any thread count."""

from __future__ import annotations

import numpy as np
import pytest

import forceflow as ff
from conftest import HANDS

S = ff.STATUS


def dataset(seed: int, n: int) -> tuple:  # type: ignore[type-arg]
    """Paper-hand grasps around three objects: the closing's postures at random positions,
    most as they are, some pressed in (penetration), some opened (fewer contacts), with
    scaled torques and small tilts, so that every outcome occurs."""
    rng = np.random.default_rng(seed)
    hand = ff.Hand.paper()
    objects = [ff.Object.sphere(0.2), ff.Object.tsuzumi(0.1), ff.Object.cylinder(0.15, 0.5)]
    idx = rng.integers(0, len(objects), n)
    poses = np.zeros((n, 6))
    angles = np.zeros((n, 6))
    for i in range(n):
        while True:
            p_g = (rng.uniform(-0.06, 0.06), rng.uniform(-0.08, 0.08), rng.uniform(-0.32, -0.2))
            post = ff.envelop(hand, objects[idx[i]].at(p_g))
            if isinstance(post, ff.Posture) or rng.uniform() < 0.1:
                break
        poses[i, :3] = p_g
        q = post.angles if isinstance(post, ff.Posture) else np.full(6, 0.8)
        kind = rng.uniform()
        angles[i] = q + (0.04 if kind < 0.1 else -0.04 if kind < 0.2 else 0.0) * rng.uniform(0, 1, 6)
        if kind > 0.9:
            poses[i, 3:] = rng.normal(0.0, 0.01, 3)
    torques = np.tile(ff.paper_torques(), (n, 1)) * rng.uniform(0.2, 2.0, (n, 6))
    return hand, objects, idx, poses, angles, torques


def single(hand: ff.Hand, obj: ff.Object, pose: np.ndarray, q: np.ndarray, t: np.ndarray) -> tuple:  # type: ignore[type-arg]
    """One grasp by the single calls: (status, slides, min_min, max_max, contacts)."""
    o = obj.at(pose[:3], pose[3:])
    try:
        p = ff.posture_at(hand, o, q)
    except ff.PenetrationError as e:
        code = S["outside"] if "palm" in str(e) else S["penetration"]
        return code, [0, 0, 0], [np.nan] * 3, [np.nan] * 3, 0
    except ff.NumericalError:
        return S["undetermined"], [0, 0, 0], [np.nan] * 3, [np.nan] * 3, 0
    except ff.ForceflowError:
        return S["error"], [0, 0, 0], [np.nan] * 3, [np.nan] * 3, 0
    try:
        r = ff.sliding_test(ff.Phi(p, t))
    except ff.ForceflowError:
        return S["error"], [0, 0, 0], [np.nan] * 3, [np.nan] * 3, 0
    rank = {S["infeasible"]: 3, S["undetermined"]: 2, S["unbounded"]: 1, S["ok"]: 0}
    status = max((int(c) for c in r["status"]), key=lambda c: rank.get(c, 4))
    return status, list(r["slides"]), list(r["min_min"]), list(r["max_max"]), p.contact_count


def test_score_grasps_equals_single_calls() -> None:
    hand, objects, idx, poses, angles, torques = dataset(7, 400)
    clean = ff.score_grasps(hand, objects, idx, poses, angles, torques)
    # Bad rows: a NaN angle, an index past the objects, a NaN torque where a verdict was.
    bad_torque = int(np.flatnonzero(clean["status"] == S["ok"])[0])
    angles[3, 2] = np.nan
    idx[5] = 9
    torques[bad_torque, 0] = np.nan
    out = ff.score_grasps(hand, objects, idx, poses, angles, torques)
    assert set(out) == {"status", "slides", "min_min", "max_max", "contacts"}
    assert out["status"].dtype == np.int8 and out["slides"].shape == (400, 3)
    for i in range(400):
        if idx[i] >= len(objects):
            ref = (S["error"], [0, 0, 0], [np.nan] * 3, [np.nan] * 3, 0)
        else:
            ref = single(hand, objects[idx[i]], poses[i], angles[i], torques[i])
        assert out["status"][i] == ref[0], i
        assert list(out["slides"][i]) == ref[1], i
        np.testing.assert_array_equal(out["min_min"][i], ref[2])
        np.testing.assert_array_equal(out["max_max"][i], ref[3])
        assert out["contacts"][i] == ref[4], i
    for k in (3, 5, bad_torque):
        assert out["status"][k] == S["error"]
    # With errors=True, each row's reason: empty exactly for the verdicts, the cause otherwise.
    why = ff.score_grasps(hand, objects, idx, poses, angles, torques, errors=True)
    assert set(why) == set(out) | {"errors"}
    np.testing.assert_array_equal(why["status"], out["status"])
    assert len(why["errors"]) == 400
    for i, e in enumerate(why["errors"]):
        assert (e == "") == (out["status"][i] == S["ok"]), (i, e)
    assert "object index 9" in why["errors"][5]
    assert "finite" in why["errors"][3].lower() or "nan" in why["errors"][3].lower(), why["errors"][3]
    assert all(why["errors"][i] for i in np.flatnonzero(out["status"] == S["penetration"]))
    seen = set(int(c) for c in out["status"])
    # Verdicts, penetrations and no-equilibrium rows all occur in this dataset.
    assert {S["ok"], S["penetration"], S["infeasible"], S["error"]} <= seen, seen
    assert (out["slides"][out["status"] == S["ok"]] != 0).any()


def test_same_result_for_any_thread_count() -> None:
    hand, objects, idx, poses, angles, torques = dataset(11, 1500)
    one = ff.score_grasps(hand, objects, idx, poses, angles, torques, threads=1)
    two = ff.score_grasps(hand, objects, idx, poses, angles, torques, threads=2)
    default = ff.score_grasps(hand, objects, idx, poses, angles, torques)
    for k in one:
        np.testing.assert_array_equal(one[k], two[k])
        np.testing.assert_array_equal(one[k], default[k])


def test_coupled_hand_rows() -> None:
    hand = ff.Hand.from_urdf(str(HANDS / "bh8_class.urdf")).with_held({"j11": 0.0})
    obj = ff.Object.sphere(0.035)
    p = ff.envelop(hand, obj.at((0.0, 0.005, 0.11)), tip_contacts=True)
    assert isinstance(p, ff.Posture)
    n = 50
    poses = np.tile([0.0, 0.005, 0.11, 0.0, 0.0, 0.0], (n, 1))
    poses[:, 2] += np.linspace(-0.002, 0.002, n)
    angles = np.tile(p.angles, (n, 1))
    torques = np.tile([0.0, 0.3, 0.3, 0.3], (n, 1))
    out = ff.score_grasps(hand, [obj], np.zeros(n, dtype=np.int64), poses, angles, torques)
    for i in range(n):
        ref = single(hand, obj, poses[i], angles[i], torques[i])
        assert out["status"][i] == ref[0]
        np.testing.assert_array_equal(out["min_min"][i], ref[2])


@pytest.mark.parametrize(
    "change,message",
    [
        (lambda a: a.update(poses=np.zeros((3, 5))), "poses: shape"),
        (lambda a: a.update(angles=np.zeros((4, 5))), "angles: shape"),
        (lambda a: a.update(torques=np.zeros((4, 2))), "torques: shape"),
        (lambda a: a.update(object_index=np.zeros((4, 1))), "object_index"),
        (lambda a: a.update(cone="round"), "cone"),
        (lambda a: a.update(axes="xq"), "axes"),
        (lambda a: a.update(mu=-1.0), "negative"),
        (lambda a: a.update(tolerance=0.0), "tolerance"),
        (lambda a: a.update(threads=0), "threads"),
    ],
)
def test_bad_batches_raise_invalid_input(change: object, message: str) -> None:
    args = dict(
        hand=ff.Hand.paper(), objects=[ff.Object.sphere(0.2)], object_index=np.zeros(4, dtype=np.int64),
        poses=np.zeros((4, 6)), angles=np.zeros((4, 6)), torques=np.zeros((4, 6)),
    )
    change(args)  # type: ignore[operator]
    with pytest.raises(ff.InvalidInputError, match=message):
        ff.score_grasps(**args)  # type: ignore[arg-type]
