"""Scores a grasp dataset with Ray Data: ``map_batches`` over ``forceflow.score_grasps``, the
hand and objects loaded once per worker.

    python examples/python/ray_scoring.py --hand FILE.urdf --object sphere:R [--object tsuzumi:r ...]
        --input grasps.npz --out results.parquet [--mu M] [--address ADDR] [--batch-size B]

``grasps.npz`` holds ``object_index`` (N,), ``poses`` (N, 6), ``angles`` (N, A) and
``torques`` (N, A); ``--grasps N --objects M --seed S`` instead of ``--input`` generates a
dataset (the closing's postures of the hand around the first ``M`` objects given, cycled).
``results.parquet`` has one row per grasp, in input order: ``status``, ``slides_x`` ...,
``min_min_x`` ... ``max_max_z`` and ``contacts``. Without ``--address`` Ray runs on this
machine; with it, the same script runs on a cluster.
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any, Dict, List, Optional, Sequence

import numpy as np
import numpy.typing as npt

import forceflow as ff

AXES = "xyz"


def parse_object(spec: str) -> ff.Object:
    """``sphere:R``, ``tsuzumi:r``, ``cylinder:R,H`` or ``mesh:FILE``, as the ``grasp`` tool."""
    kind, _, arg = spec.partition(":")
    try:
        if kind == "sphere":
            return ff.Object.sphere(float(arg))
        if kind == "tsuzumi":
            return ff.Object.tsuzumi(float(arg))
        if kind == "cylinder":
            r, h = (float(x) for x in arg.split(","))
            return ff.Object.cylinder(r, h)
        if kind == "mesh":
            return ff.Object.mesh(arg)
    except ValueError as e:
        if isinstance(e, ff.ForceflowError):
            raise
        raise ff.InvalidInputError(f"bad object {spec!r}: {e}") from None
    raise ff.InvalidInputError(
        f"bad object {spec!r}: use sphere:R, tsuzumi:r, cylinder:R,H or mesh:FILE"
    )


def make_dataset(
    hand: ff.Hand, objects: Sequence[ff.Object], n: int, seed: int, torque: float = 0.3
) -> Dict[str, npt.NDArray[Any]]:
    """``n`` grasps: for each object, up to 64 closing postures at random positions in front
    of the palm; rows draw one, tilt the object a little and scale the torques."""
    rng = np.random.default_rng(seed)
    point, normal = (np.array(v) for v in hand.palm)
    acts = len(hand.actuator_names)
    bases: List[List[tuple]] = []  # type: ignore[type-arg]
    for obj in objects:
        found: List[tuple] = []  # type: ignore[type-arg]
        reach = 4.0 * obj.bounding_radius
        for _ in range(400):
            if len(found) == 64:
                break
            p_g = point + normal * rng.uniform(0.5, 3.0) * obj.bounding_radius
            p_g = p_g + rng.uniform(-0.5, 0.5, 3) * reach * (1.0 - np.abs(normal))
            post = ff.envelop(hand, obj.at(tuple(p_g)), tip_contacts=True)
            if isinstance(post, ff.Posture):
                found.append((p_g, post.angles))
        if not found:
            found.append((point + normal * 2.0 * obj.bounding_radius, np.zeros(acts)))
        bases.append(found)
    index = rng.integers(0, len(objects), n).astype(np.int64)
    poses = np.zeros((n, 6))
    angles = np.zeros((n, acts))
    for i in range(n):
        p_g, q = bases[index[i]][rng.integers(0, len(bases[index[i]]))]
        poses[i, :3] = p_g
        poses[i, 3:] = rng.normal(0.0, 0.01, 3)
        angles[i] = q
    torques = torque * rng.uniform(0.5, 1.5, (n, acts))
    return {"object_index": index, "poses": poses, "angles": angles, "torques": torques}


def columns(out: Dict[str, npt.NDArray[Any]], axes: str = AXES) -> Dict[str, npt.NDArray[Any]]:
    """``score_grasps``' result as the parquet file's columns."""
    cols: Dict[str, npt.NDArray[Any]] = {"status": out["status"]}
    for name in ("slides", "min_min", "max_max"):
        for j, a in enumerate(axes):
            cols[f"{name}_{a}"] = np.ascontiguousarray(out[name][:, j])
    cols["contacts"] = out["contacts"]
    return cols


def flat(data: Dict[str, npt.NDArray[Any]]) -> Dict[str, npt.NDArray[Any]]:
    """The dataset as scalar columns (``row``, ``object_index``, ``poses_0`` ... ``poses_5``,
    ``angles_0`` ..., ``torques_0`` ...): Arrow and Ray Data carry them without conversion."""
    n = len(data["object_index"])
    cols: Dict[str, npt.NDArray[Any]] = {
        "row": np.arange(n, dtype=np.int64),
        "object_index": np.asarray(data["object_index"], dtype=np.int64),
    }
    for name in ("poses", "angles", "torques"):
        a = np.asarray(data[name], dtype=np.float64)
        if a.ndim != 2 or a.shape[0] != n:
            raise ff.InvalidInputError(f"{name}: shape {a.shape}, expected ({n}, k)")
        for j in range(a.shape[1]):
            cols[f"{name}_{j}"] = np.ascontiguousarray(a[:, j])
    return cols


def unflat(batch: Dict[str, npt.NDArray[Any]], name: str) -> npt.NDArray[np.float64]:
    """The ``(n, k)`` array of ``name`` from a batch of scalar columns."""
    k = sum(1 for c in batch if c.startswith(name + "_"))
    return np.column_stack([batch[f"{name}_{j}"] for j in range(k)]).astype(np.float64)


class Scorer:
    """A Ray Data actor: loads the hand and objects once, then scores batches."""

    def __init__(self, hand: str, objects: Sequence[str], mu: Optional[float]) -> None:
        self.hand = ff.Hand.from_urdf(hand)
        self.objects = [parse_object(s) for s in objects]
        self.mu = mu

    def __call__(self, batch: Dict[str, npt.NDArray[Any]]) -> Dict[str, npt.NDArray[Any]]:
        out = ff.score_grasps(
            self.hand,
            self.objects,
            batch["object_index"],
            unflat(batch, "poses"),
            unflat(batch, "angles"),
            unflat(batch, "torques"),
            mu=self.mu,
        )
        cols = columns(out)
        cols["row"] = batch["row"]
        return cols


def score_on_ray(
    hand: str,
    objects: Sequence[str],
    data: Dict[str, npt.NDArray[Any]],
    mu: Optional[float],
    batch_size: int,
    address: Optional[str],
) -> Dict[str, npt.NDArray[Any]]:
    """The dataset scored with Ray Data (one actor per CPU of the cluster), back in input
    order."""
    import pyarrow as pa
    import ray

    if not ray.is_initialized():
        ray.init(address=address, include_dashboard=False, log_to_driver=False)
    cols = flat(data)
    n = len(cols["row"])
    tables = [
        pa.table({k: v[s : s + batch_size] for k, v in cols.items()}) for s in range(0, max(n, 1), batch_size)
    ]
    workers = max(1, int(ray.cluster_resources().get("CPU", 1)))
    scored = ray.data.from_arrow(tables).map_batches(
        Scorer,
        fn_constructor_args=(hand, list(objects), mu),
        batch_size=batch_size,
        batch_format="numpy",
        compute=ray.data.ActorPoolStrategy(size=workers),
    )
    parts = [b for b in scored.iter_batches(batch_size=None, batch_format="numpy") if len(b["row"])]
    if not parts:
        return columns(
            {
                "status": np.zeros(0, np.int8),
                "slides": np.zeros((0, 3), np.int8),
                "min_min": np.zeros((0, 3)),
                "max_max": np.zeros((0, 3)),
                "contacts": np.zeros(0, np.int32),
            }
        )
    merged = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    order = np.argsort(merged.pop("row"), kind="stable")
    return {k: v[order] for k, v in merged.items()}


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
    ap.add_argument("--batch-size", type=int, default=4096)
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
