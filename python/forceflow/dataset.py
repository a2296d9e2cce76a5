"""Grasp datasets at scale: scoring with Ray Data (``map_batches`` over
:func:`forceflow.score_grasps`, the hand and objects loaded once per worker process), the
column layout of ``examples/python/ray_scoring.py``'s parquet files, and a generator of
synthetic datasets. Needs ``ray[data]`` and ``pyarrow`` (``pip install "forceflow[ray]"``)
only for :func:`score_on_ray`.
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Sequence, Tuple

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
    hand: ff.Hand,
    objects: Sequence[ff.Object],
    n: int,
    seed: int,
    torques: Optional[npt.ArrayLike] = None,
    tilt: float = 0.0,
) -> Dict[str, npt.NDArray[Any]]:
    """``n`` grasps: for each object, up to 64 closing postures (the paper's rule, or the tip
    rule where it finds none) at random positions in front of the palm; each row draws one, tilts the object by up to ``tilt`` rad (normal spread)
    and scales the command ``torques`` (default 0.3 N m per actuator) by a factor in
    [0.8, 1.2]."""
    rng = np.random.default_rng(seed)
    point, normal = (np.array(v) for v in hand.palm)
    acts = len(hand.actuator_names)
    bases: List[List[tuple]] = []  # type: ignore[type-arg]
    for obj in objects:
        found: List[tuple] = []  # type: ignore[type-arg]
        reach = 4.0 * obj.bounding_radius
        # The paper's closing rule for the first half of the tries, then the tip rule of
        # real fingers if the first found nothing.
        for k in range(400):
            tip = k >= 200 and not found
            if len(found) == 64:
                break
            p_g = point + normal * rng.uniform(0.5, 3.0) * obj.bounding_radius
            p_g = p_g + rng.uniform(-0.5, 0.5, 3) * reach * (1.0 - np.abs(normal))
            post = ff.envelop(hand, obj.at(tuple(p_g)), tip_contacts=tip)
            if isinstance(post, ff.Posture):
                found.append((p_g, post.angles))
        if not found:
            found.append((point + normal * 2.0 * obj.bounding_radius, np.zeros(acts)))
        bases.append(found)
    index = rng.integers(0, len(objects), n).astype(np.int64)
    pick = (rng.uniform(0.0, 1.0, n) * np.array([len(b) for b in bases])[index]).astype(np.int64)
    table_p = np.concatenate([np.array([p for p, _ in b]) for b in bases])
    table_q = np.concatenate([np.array([q for _, q in b]) for b in bases])
    first = np.concatenate([[0], np.cumsum([len(b) for b in bases])[:-1]]).astype(np.int64)
    rows = first[index] + pick
    poses = np.zeros((n, 6))
    poses[:, :3] = table_p[rows]
    poses[:, 3:] = rng.normal(0.0, tilt, (n, 3)) if tilt > 0 else 0.0
    angles = table_q[rows].reshape(n, acts)
    base = np.full(acts, 0.3) if torques is None else np.asarray(torques, dtype=np.float64)
    command = base[None, :] * rng.uniform(0.8, 1.2, (n, 1))
    return {"object_index": index, "poses": poses, "angles": angles, "torques": command}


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


#: Per worker process: the hand and objects of each (hand file, object specs), loaded once.
_LOADED: Dict[Tuple[str, Tuple[str, ...]], Tuple[ff.Hand, List[ff.Object]]] = {}


def loaded(hand: str, objects: Sequence[str]) -> Tuple[ff.Hand, List[ff.Object]]:
    """The hand and objects of this worker process, loaded on first use."""
    key = (hand, tuple(objects))
    if key not in _LOADED:
        _LOADED[key] = (ff.Hand.from_urdf(hand), [parse_object(s) for s in objects])
    return _LOADED[key]


def score_batch(
    batch: Dict[str, npt.NDArray[Any]],
    hand: str,
    objects: Sequence[str],
    mu: Optional[float],
    threads: Optional[int],
) -> Dict[str, npt.NDArray[Any]]:
    """One Ray Data batch of scalar columns (:func:`flat`) scored by ``score_grasps``."""
    h, objs = loaded(hand, objects)
    out = ff.score_grasps(
        h,
        objs,
        batch["object_index"],
        unflat(batch, "poses"),
        unflat(batch, "angles"),
        unflat(batch, "torques"),
        mu=mu,
        threads=threads,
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
    threads: Optional[int] = None,
) -> Dict[str, npt.NDArray[Any]]:
    """The dataset scored with Ray Data (``map_batches`` over :func:`score_batch`), back in
    input order. Starts Ray (``address``: a cluster; ``None``: this machine) unless it runs."""
    import pyarrow as pa
    import ray

    if not ray.is_initialized():
        ray.init(address=address, include_dashboard=False, log_to_driver=False)
    cols = flat(data)
    n = len(cols["row"])
    tables = [
        pa.table({k: v[s : s + batch_size] for k, v in cols.items()}) for s in range(0, max(n, 1), batch_size)
    ]
    # Tasks on Ray's worker processes; each process loads the hand and objects once (module
    # state of forceflow.dataset) and scores on `threads` rayon threads (None: all cores,
    # measured faster here than one thread per task: docs/performance.md).
    scored = ray.data.from_arrow(tables).map_batches(
        score_batch,
        fn_kwargs={"hand": hand, "objects": list(objects), "mu": mu, "threads": threads},
        batch_size=batch_size,
        batch_format="numpy",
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


