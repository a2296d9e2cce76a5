"""Gradient ascent on a sphere's placement in the paper hand, against a dense grid.

The objective is the guaranteed margin toward the palm: the paper hand's palm faces -z, so
the sphere is guaranteed to slide toward it when {f_z^min}^min > 0, and that value (N) is the
margin. At each placement the hand closes onto the sphere by the paper's rule (``envelop``),
and ``sliding_test(..., gradients=True)`` gives the margin with its derivative with respect to
the placement through the closing (``d_min_min["pose"]``, the angles following the object).

From random starts in the box, normalised gradient steps climb the margin (where a step would
leave U_G, the gradient with some components dropped moves along its edge; a step that finds
nothing better is halved); a dense grid over the same box is the
reference. Prints a table and exits non-zero unless the ascent's best is within 1 % of the
grid's with at least 10x fewer evaluations (one evaluation: a closing, Phi and Theorem 1).

    python examples/python/optimize_grasp.py [--starts 8] [--seed 1]
"""

from __future__ import annotations

import argparse
import sys
from typing import Optional, Tuple

import numpy as np

import forceflow as ff

RADIUS = 0.2
LOW = np.array([-0.15, -0.15, -0.40])
HIGH = np.array([0.15, 0.15, -0.15])


class Counter:
    """The objective, counting its evaluations."""

    def __init__(self) -> None:
        self.hand = ff.Hand.paper()
        self.tau = ff.paper_torques()
        self.calls = 0

    def __call__(self, p: np.ndarray, gradient: bool = False) -> Tuple[Optional[float], Optional[np.ndarray]]:
        """The margin at placement ``p`` (None outside U_G or without a verdict), and its
        gradient with respect to the placement when asked."""
        self.calls += 1
        post = ff.envelop(self.hand, ff.Object.sphere(RADIUS, position=tuple(float(v) for v in p)))
        if not isinstance(post, ff.Posture):
            return None, None
        out = ff.sliding_test(ff.Phi(post, self.tau), "z", gradients=gradient)
        if out["status"][0] != 0:
            return None, None
        value = float(out["min_min"][0])
        if not gradient:
            return value, None
        g = np.asarray(out["d_min_min"]["pose"][0, :3], dtype=float)
        return value, (g if np.all(np.isfinite(g)) else None)


def grid(f: Counter, n: Tuple[int, int, int]) -> Tuple[float, np.ndarray]:
    """The best margin over an n[0] x n[1] x n[2] grid of the box."""
    best, at = -np.inf, LOW
    for x in np.linspace(LOW[0], HIGH[0], n[0]):
        for y in np.linspace(LOW[1], HIGH[1], n[1]):
            for z in np.linspace(LOW[2], HIGH[2], n[2]):
                p = np.array([x, y, z])
                v, _ = f(p)
                if v is not None and v > best:
                    best, at = v, p
    return best, at


def ascend(f: Counter, p: np.ndarray, step: float = 0.02, floor: float = 1e-4) -> Tuple[float, np.ndarray]:
    """Normalised gradient ascent from a placement inside U_G. Where the gradient's step leaves
    U_G (the margin often grows toward its edge) the step follows the gradient with some of its
    components dropped, along the edge; a step that finds nothing better is halved."""
    v, g = f(p, gradient=True)
    assert v is not None
    masks = [np.array(m, dtype=float) for m in
             ((1, 1, 1), (0, 1, 1), (1, 0, 1), (1, 1, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1))]
    while step > floor and g is not None and np.linalg.norm(g) > 0:
        for m in masks:
            d = g * m
            if np.linalg.norm(d) == 0:
                continue
            q = np.clip(p + step * d / np.linalg.norm(d), LOW, HIGH)
            w, h = f(q, gradient=True)
            if w is not None and w > v:
                p, v, g = q, w, h
                step *= 1.5
                break
        else:
            step *= 0.5
    return v, p


def main() -> int:
    ap = argparse.ArgumentParser(description="Gradient ascent on a sphere's placement against a dense grid.")
    ap.add_argument("--starts", type=int, default=8)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    f = Counter()
    grid_best, grid_at = grid(f, (31, 31, 26))
    grid_calls = f.calls
    f.calls = 0
    rng = np.random.default_rng(args.seed)
    best, best_at = -np.inf, LOW
    for _ in range(args.starts):
        # A random start inside U_G (each try counts).
        while True:
            p = rng.uniform(LOW, HIGH)
            v, _ = f(p)
            if v is not None:
                break
        v, p = ascend(f, p)
        if v > best:
            best, best_at = v, p
    ascent_calls = f.calls
    print(f"{'method':<16}{'evaluations':>12}{'best margin (N)':>18}   placement (m)")
    print(f"{'dense grid':<16}{grid_calls:>12}{grid_best:>18.4f}   {np.round(grid_at, 4)}")
    print(f"{'gradient ascent':<16}{ascent_calls:>12}{best:>18.4f}   {np.round(best_at, 4)}")
    ratio = grid_calls / ascent_calls
    print(f"ascent / grid: {best / grid_best:.4f} of the best with {ratio:.1f}x fewer evaluations")
    ok = best >= grid_best - 0.01 * abs(grid_best) and ratio >= 10.0
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
