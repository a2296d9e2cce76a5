"""Transition reports and torque synthesis against independent computations: Theorem 1 at a
pipe's single sample, and the proven bound against a grid of commands."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest

import forceflow as ff

TSUZUMI = ff.Object.tsuzumi(0.1)
Z = (-0.23, -0.21)


def test_a_point_pipe_is_theorem_1_at_its_point() -> None:
    hand, tau = ff.Hand.paper(), ff.paper_torques()
    p_g = (0.02, 0.04, -0.22)
    pipe = {"base": (0.02, 0.04, 0.0), "radius": 0.0, "z_range": (-0.22, -0.22), "goal": 1}
    r = ff.transition_report(hand, TSUZUMI, pipe, tau, sections=1, rings=1, angles=3)
    post = ff.envelop(hand, TSUZUMI.at(p_g))
    assert isinstance(post, ff.Posture)
    t1 = ff.sliding_test(ff.Phi(post, tau), axes="z")
    assert r["condition_i"]["samples"] >= 1
    assert r["condition_i"]["worst_margin"] == pytest.approx(t1["min_min"][0], abs=1e-8)
    assert r["condition_i"]["pass"] == (t1["slides"][0] == 1)
    np.testing.assert_allclose(r["condition_i"]["worst_at"], p_g, atol=1e-12)


CANDIDATES = [{"base": (x, 0.0, 0.0), "radius": rad, "z_range": Z} for x in (0.0, 0.04) for rad in (0.03, 0.09)]


def margin(report: dict) -> float:  # type: ignore[type-arg]
    if report["excluded"]:
        return -np.inf
    return float(min(report["condition_i"]["worst_margin"], report["condition_ii"]["worst_margin"]))


def test_synthesis_bound_holds_against_a_grid_and_its_best_is_what_it_says() -> None:
    hand = ff.Hand.paper()
    s = ff.synthesize(hand, TSUZUMI, CANDIDATES, lower=(0.05, 0.0), upper=(1.5, 0.6), shared=True,
                      sections=3, rings=1, angles=8)
    assert s["proven"] and s["proof"]["gap"] <= 1e-3 + 1e-12
    best = s["best"]
    assert s["upper_bound"] >= best["margin"] - 1e-12
    # The best command through the best pipe: the report recomputed from scratch agrees.
    tau = np.array(best["torques"]["joints"]).ravel() if isinstance(best["torques"], dict) else np.ravel(best["torques"])
    r = ff.transition_report(hand, TSUZUMI, CANDIDATES[s["pipe"]], tau, sections=3, rings=1, angles=8)
    assert margin(r) == pytest.approx(best["margin"], abs=1e-9)
    assert r["stable"] == s["stable"]
    # No command of a 5 x 5 grid over the box does better than the proven bound on any pipe.
    top = -np.inf
    for t1, t2 in itertools.product(np.linspace(0.05, 1.5, 5), np.linspace(0.0, 0.6, 5)):
        for pipe in CANDIDATES:
            rep = ff.transition_report(hand, TSUZUMI, pipe, [t1, t2] * 3, sections=3, rings=1, angles=8)
            top = max(top, margin(rep))
    assert np.isfinite(top) and top <= s["upper_bound"] + 1e-9


def test_pipe_and_box_errors() -> None:
    hand, tau = ff.Hand.paper(), ff.paper_torques()
    with pytest.raises(ff.InvalidInputError, match="radius"):
        ff.transition_report(hand, TSUZUMI, {"base": (0, 0, 0), "z_range": Z}, tau)
    with pytest.raises(ff.InvalidInputError, match="axis"):
        ff.transition_report(hand, TSUZUMI, {"base": (0, 0, 0), "radius": 0.1, "z_range": Z, "axis": (0, 0, 0)}, tau)
    with pytest.raises(ff.InvalidInputError, match="goal"):
        ff.transition_report(hand, TSUZUMI, {"base": (0, 0, 0), "radius": 0.1, "z_range": Z, "goal": 3}, tau)
    with pytest.raises(ff.InvalidInputError):
        ff.transition_report(hand, TSUZUMI, {"base": (0, 0, 0), "radius": -0.1, "z_range": Z}, tau)
    with pytest.raises(ff.InvalidInputError, match="pipe"):
        ff.synthesize(hand, TSUZUMI, [], lower=(0.0, 0.0), upper=(1.0, 1.0), shared=True)
    with pytest.raises(ff.InvalidInputError):
        ff.synthesize(hand, TSUZUMI, CANDIDATES, lower=(1.0, 0.0), upper=(0.0, 1.0), shared=True)


def test_the_worst_margin_gradient_matches_central_differences_of_the_report() -> None:
    # Every differentiable entry against the median of central differences of the reports'
    # worst margin (steps 1e-5, 2e-5, 4e-5 N m), to 1e-6 relative plus 1e-9 N, with the
    # inscribed pyramid and with exact cones (the SOCP's duals).
    hand = ff.Hand.paper()
    tau = np.array([0.42, 0.13, 0.55, 0.08, 0.61, 0.12])
    for cone in ("inscribed", "exact"):
        kw = dict(sections=3, rings=1, angles=8, cone=cone)
        checked = 0
        for pipe in CANDIDATES:
            r = ff.transition_report(hand, TSUZUMI, pipe, tau, gradients=True, **kw)
            g = r["worst_margin_gradient"]
            if g is None:
                assert r["excluded"] and "no worst margin" in r["worst_margin_gradient_reason"]
                continue
            assert g["margin"] == pytest.approx(margin(r), abs=1e-9)
            assert g["condition"] in ("i", "ii") and len(g["at"]) == 3
            assert isinstance(g["torques"], np.ndarray) and g["torques"].shape == (6,)
            if not g["differentiable"]:
                continue
            for j in range(6):
                fd = []
                for h in (1e-5, 2e-5, 4e-5):
                    up, down = tau.copy(), tau.copy()
                    up[j] += h
                    down[j] -= h
                    fd.append((margin(ff.transition_report(hand, TSUZUMI, pipe, up, **kw))
                               - margin(ff.transition_report(hand, TSUZUMI, pipe, down, **kw))) / (2 * h))
                want = float(np.median(fd))
                assert abs(want - g["torques"][j]) <= 1e-6 * abs(g["torques"][j]) + 1e-9, (cone, pipe, j, want, g)
                checked += 1
        assert checked >= 6, cone
    # Without gradients the report has no such key.
    assert "worst_margin_gradient" not in ff.transition_report(hand, TSUZUMI, CANDIDATES[0], tau, sections=3, rings=1, angles=8)
