"""Scores a grasp dataset with Ray Data: ``map_batches`` over ``forceflow.score_grasps``, the
hand and objects loaded once per worker (``forceflow.dataset``).

    python examples/python/ray_scoring.py --hand FILE.urdf --object sphere:R [--object tsuzumi:r ...]
        --input grasps.npz --out results.parquet [--mu M] [--address ADDR] [--batch-size B]

``grasps.npz`` holds ``object_index`` (N,), ``poses`` (N, 6), ``angles`` (N, A) and
``torques`` (N, A); ``--grasps N --objects M --seed S`` instead of ``--input`` generates a
dataset (the closing's postures of the hand around ``M`` objects, the ``--object`` specs
cycled). ``results.parquet`` has one row per grasp, in input order: ``status``,
``slides_x`` ..., ``min_min_x`` ... ``max_max_z`` and ``contacts``. Without ``--address`` Ray
runs on this machine; with it, the same script runs on a cluster.
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Optional, Sequence

import numpy as np

import forceflow as ff
from forceflow.dataset import make_dataset, parse_object, score_on_ray


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--hand", required=True)
    ap.add_argument("--object", action="append", required=True, dest="objects")
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--input")
    src.add_argument("--grasps", type=int)
    ap.add_argument("--objects", type=int, default=None, dest="n_objects")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", required=True)
    ap.add_argument("--mu", type=float, default=None)
    ap.add_argument("--address", default=None)
    ap.add_argument("--batch-size", type=int, default=125_000)
    args = ap.parse_args(argv)
    if args.batch_size < 1:
        ap.error("--batch-size must be at least 1")
    hand = ff.Hand.from_urdf(args.hand)
    if args.input:
        with np.load(args.input) as z:
            data = {k: np.asarray(z[k]) for k in ("object_index", "poses", "angles", "torques")}
    else:
        m = args.n_objects or len(args.objects)
        specs = [args.objects[i % len(args.objects)] for i in range(m)]
        args.objects = specs
        data = make_dataset(hand, [parse_object(s) for s in specs], args.grasps, args.seed)
    t0 = time.perf_counter()
    cols = score_on_ray(args.hand, args.objects, data, args.mu, args.batch_size, args.address)
    dt = time.perf_counter() - t0
    import pyarrow as pa
    import pyarrow.parquet as pq

    pq.write_table(pa.table(cols), args.out)
    n = len(cols["status"])
    print(f"scored {n} grasps in {dt:.2f} s ({n / dt:.0f} per second) -> {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
