"""The Python package's speed rows (docs/performance.md), measured in one run:

    python examples/python/bench_python.py [--grasps N] [--ray-grasps M] [--json]

1. One grasp of the paper hand at given angles (posture_at, Phi, sliding_test along x, y, z)
   from Python, against the same chain in Rust (``bench_report --chain``, built here), best of
   5 runs each.
2. ``score_grasps`` on the paper hand with given angles: grasps per second on all cores.
3. Ray Data on a local Ray (``examples/python/ray_scoring.py``'s ``score_on_ray``, Ray's start
   excluded) against in-process ``score_grasps`` on the same grasps.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import time
from pathlib import Path
from typing import Any, Callable, Dict

import numpy as np

import forceflow as ff

REPO = Path(__file__).resolve().parents[2]


def best_of(f: Callable[[], None], reps: int = 5) -> float:
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def rust_chain_us() -> float:
    subprocess.run(["cargo", "build", "--quiet", "--release", "--example", "bench_report"], cwd=REPO, check=True)
    out = subprocess.run([str(REPO / "target/release/examples/bench_report"), "--chain"], capture_output=True,
                         text=True, check=True)
    return float(json.loads(out.stdout.strip().splitlines()[-1])["chain_us"])


def python_chain_us(iters: int = 20000) -> float:
    hand, tau = ff.Hand.paper(), ff.paper_torques()
    obj = ff.Object.sphere(0.2, position=(0.02, 0.04, -0.25))
    post = ff.envelop(hand, obj)
    assert isinstance(post, ff.Posture)
    q = post.angles

    def run() -> None:
        for _ in range(iters):
            ff.sliding_test(ff.Phi(ff.posture_at(hand, obj, q), tau))

    return best_of(run) / iters * 1e6


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--grasps", type=int, default=200_000)
    ap.add_argument("--ray-grasps", type=int, default=1_000_000)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    rows: Dict[str, Any] = {"cores": os.cpu_count()}
    rows["rust_chain_us"] = rust_chain_us()
    rows["python_chain_us"] = python_chain_us()
    rows["chain_ratio"] = rows["python_chain_us"] / rows["rust_chain_us"]

    rs = ff.dataset
    hand_file = str(REPO / "examples/data/hands/paper_hand.urdf")
    specs = ["sphere:0.2", "tsuzumi:0.1"]
    hand = ff.Hand.from_urdf(hand_file)
    objects = [rs.parse_object(s) for s in specs]
    data = rs.make_dataset(hand, objects, max(args.grasps, args.ray_grasps), seed=1, torques=ff.paper_torques())

    def score(n: int) -> Dict[str, Any]:
        return ff.score_grasps(hand, objects, data["object_index"][:n], data["poses"][:n], data["angles"][:n],
                               data["torques"][:n])

    n = args.grasps
    t = best_of(lambda: None if score(n) is None else None, reps=3)
    rows["score_grasps_per_s"] = n / t
    status = score(n)["status"]
    rows["score_statuses"] = {k: int(v) for k, v in zip(ff.STATUS, np.bincount(status, minlength=7))}
    # The same rate on grasps that all reach a verdict (every LP solved, none cut short by an
    # empty Phi): the verdict rows above, repeated to n.
    ok = np.flatnonzero(status == ff.STATUS["ok"])
    pick = ok[np.arange(n) % len(ok)]
    verdict = {k: v[pick] for k, v in data.items()}

    def score_verdict() -> None:
        out = ff.score_grasps(hand, objects, verdict["object_index"], verdict["poses"], verdict["angles"],
                              verdict["torques"])
        assert (out["status"] == 0).all()

    rows["score_verdicts_per_s"] = n / best_of(score_verdict, reps=3)

    import ray

    ray.init(include_dashboard=False, log_to_driver=False)
    m = args.ray_grasps
    sub = {k: v[:m] for k, v in data.items()}
    in_process = best_of(lambda: None if score(m) is None else None, reps=2)
    rs.score_on_ray(hand_file, specs, {k: v[:1000] for k, v in sub.items()}, None, 1000, None)  # warm the actors' imports
    t0 = time.perf_counter()
    cols = rs.score_on_ray(hand_file, specs, sub, None, 125_000, None)
    on_ray = time.perf_counter() - t0
    assert np.array_equal(cols["status"], score(m)["status"])
    rows["ray_grasps"] = m
    rows["in_process_per_s"] = m / in_process
    rows["ray_local_per_s"] = m / on_ray
    rows["ray_ratio"] = on_ray / in_process
    ray.shutdown()
    if args.json:
        print(json.dumps(rows))
    else:
        print(f"one grasp (posture_at + Phi + sliding_test): Python {rows['python_chain_us']:.1f} us, "
              f"Rust {rows['rust_chain_us']:.1f} us, ratio {rows['chain_ratio']:.2f}")
        print(f"score_grasps, paper hand, given angles: {rows['score_grasps_per_s']:.0f} grasps/s on "
              f"{rows['cores']} cores ({n} grasps; {rows['score_statuses']}); "
              f"{rows['score_verdicts_per_s']:.0f} grasps/s when every grasp reaches a verdict")
        print(f"{m} grasps: in-process {rows['in_process_per_s']:.0f}/s, Ray local {rows['ray_local_per_s']:.0f}/s, "
              f"time ratio {rows['ray_ratio']:.2f}")


if __name__ == "__main__":
    main()
