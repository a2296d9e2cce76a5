"""forceflow: transition stability of enveloped objects under constant joint torques.

When a multi-fingered hand holds constant joint torques and the object slides along the links
toward the palm, where is the object guaranteed to go? This package wraps the Rust crate
``forceflow``: hands from URDF, objects, enveloping postures, the wrench set Phi, Theorem 1's
sliding test, force-flow diagrams, and ``score_grasps`` for grasp datasets. See
``docs/python.md`` for the whole API and the status codes.
"""

from __future__ import annotations

import json
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

from . import _forceflow
from ._errors import (
    ForceflowError,
    InternalError,
    InvalidInputError,
    MeshError,
    NumericalError,
    PenetrationError,
    TooLargeError,
    UrdfError,
)
from ._forceflow import Diagram, Hand, Object, Outside, Phi, Posture, paper_figure

__all__ = [
    "STATUS",
    "Diagram",
    "ForceflowError",
    "Hand",
    "InternalError",
    "InvalidInputError",
    "MeshError",
    "NumericalError",
    "Object",
    "Outside",
    "PenetrationError",
    "Phi",
    "Posture",
    "TooLargeError",
    "UrdfError",
    "envelop",
    "force_flow",
    "paper_figure",
    "paper_torques",
    "phi_extremes",
    "posture_at",
    "project",
    "score_grasps",
    "sliding_test",
]

#: The status codes of ``score_grasps`` (per grasp) and ``sliding_test`` (per axis).
STATUS: Dict[str, int] = {
    "ok": 0,
    "outside": 1,
    "penetration": 2,
    "infeasible": 3,
    "unbounded": 4,
    "undetermined": 5,
    "error": 6,
}
_STATUS_NAMES = {v: k for k, v in STATUS.items()}


def envelop(hand: Hand, obj: Object, tip_contacts: bool = False) -> Union[Posture, Outside]:
    """Closes ``hand`` onto ``obj`` by the paper's closing rule: a :class:`Posture`, or an
    :class:`Outside` (falsy) whose ``reason`` says why the position is outside U_G."""
    return _forceflow.envelop_(hand, obj, tip_contacts)


def posture_at(
    hand: Hand,
    obj: Object,
    angles: Union[npt.ArrayLike, Mapping[str, float]],
    tolerance: Optional[float] = None,
) -> Posture:
    """The posture of ``hand`` at ``angles`` (one per actuator in ``hand.actuator_names``
    order, or a ``{joint name: angle}`` dict) around ``obj``. Every link within ``tolerance``
    (m; default 1e-3 of the object's bounding radius) touches. Raises
    :class:`PenetrationError` when a link, or the object through the palm, goes deeper."""
    if isinstance(angles, Mapping):
        return _forceflow.posture_at_(hand, obj, dict(angles), tolerance)
    return _forceflow.posture_at_(hand, obj, _vector(angles, "angles"), tolerance)


def phi_extremes(snapshot_json: str) -> Dict[str, Any]:
    """Phi's twelve axis extremes of a snapshot (JSON text): the ``phi_extremes`` tool's
    JSON as a dict (``status``, ``force_min``, ``force_max``, ``moment_min``, ``moment_max``;
    ``None`` for an infinite side)."""
    result: Dict[str, Any] = json.loads(_forceflow.phi_extremes_json(snapshot_json))
    return result


def sliding_test(phis: Union[Phi, Iterable[Phi]], axes: str = "xyz") -> Dict[str, Any]:
    """Theorem 1 over the Phis of an orientation set along the world force ``axes``.

    Returns per axis (arrays of ``len(axes)``): ``slides`` (int8: +1, -1, or 0 when no
    sliding is guaranteed), ``min_min`` and ``max_max`` ({f^min}^min and {f^max}^max, N;
    NaN without a verdict), ``status`` (int8 codes of :data:`STATUS`) and ``status_names``.
    """
    items = [phis] if isinstance(phis, Phi) else list(phis)
    rows = _forceflow.sliding_test_raw(items, axes)
    status = np.array([r[0] for r in rows], dtype=np.int8)
    return {
        "axes": axes,
        "slides": np.array([r[1] for r in rows], dtype=np.int8),
        "min_min": np.array([r[2] for r in rows], dtype=np.float64),
        "max_max": np.array([r[3] for r in rows], dtype=np.float64),
        "status": status,
        "status_names": [_STATUS_NAMES[int(c)] for c in status],
    }


def force_flow(
    hand: Hand,
    obj: Object,
    plane: str = "xy",
    at: float = -0.22,
    range: Sequence[float] = (-0.1, 0.1, -0.15, 0.15),
    n: int = 40,
    torques: Optional[npt.ArrayLike] = None,
    mu: Optional[float] = None,
    edges: int = 8,
    cone: str = "inscribed",
    tip_contacts: bool = False,
) -> Diagram:
    """The force-flow diagram of ``hand`` around ``obj`` on ``plane`` (``"xy"``, ``"xz"``,
    ``"yz"``) at offset ``at`` over ``range = (u0, u1, v0, v1)``, ``n`` points per axis,
    under ``torques`` (one per actuator, N m)."""
    if torques is None:
        raise InvalidInputError("force_flow: torques (one per actuator) are required")
    r = tuple(float(x) for x in range)
    if len(r) != 4:
        raise InvalidInputError(f"range: four numbers (u0, u1, v0, v1), got {len(r)}")
    return _forceflow.force_flow_(
        hand, obj, plane, float(at), r, int(n), _vector(torques, "torques"), mu, edges, cone, tip_contacts
    )


def project(snapshot_json: str, axes: str = "fx,fz") -> Dict[str, Any]:
    """Phi's exact projection onto two or three of fx, fy, fz, mx, my, mz (``"fx,fz"``): the
    ``phi_projection`` tool's JSON as a dict (vertices, facets, measure, ...)."""
    result: Dict[str, Any] = json.loads(_forceflow.project_json(snapshot_json, axes))
    return result


def paper_torques() -> npt.NDArray[np.float64]:
    """The paper's torque command, in :meth:`Hand.paper`'s actuator order (N m)."""
    return np.array(_forceflow.paper_torques(), dtype=np.float64)


def score_grasps(
    hand: Hand,
    objects: Sequence[Object],
    object_index: npt.ArrayLike,
    poses: npt.ArrayLike,
    angles: npt.ArrayLike,
    torques: npt.ArrayLike,
    mu: Optional[float] = None,
    edges: int = 8,
    cone: str = "inscribed",
    axes: str = "xyz",
    tolerance: Optional[float] = None,
    threads: Optional[int] = None,
) -> Dict[str, npt.NDArray[Any]]:
    """Theorem 1 for ``N`` grasps at once, on all cores with the GIL released.

    ``object_index`` ``(N,)`` indexes ``objects``; ``poses`` ``(N, 6)`` is x, y, z, roll,
    pitch, yaw of the object in the hand frame; ``angles`` and ``torques`` are ``(N,
    actuators)``. Returns ``status`` ``(N,)`` int8 (:data:`STATUS`), ``slides`` ``(N, k)``
    int8, ``min_min`` and ``max_max`` ``(N, k)`` float64 (NaN without a verdict) and
    ``contacts`` ``(N,)`` int32, ``k = len(axes)``. A bad row is a code in its row; the
    result is the same for any ``threads``.
    """
    index = np.ascontiguousarray(object_index, dtype=np.int64)
    if index.ndim != 1:
        raise InvalidInputError(f"object_index: shape {index.shape}, expected (N,)")
    return _forceflow.score_grasps(  # type: ignore[no-any-return]
        hand,
        list(objects),
        index,
        _matrix(poses, "poses"),
        _matrix(angles, "angles"),
        _matrix(torques, "torques"),
        mu,
        edges,
        cone,
        axes,
        tolerance,
        threads,
    )


def _vector(x: npt.ArrayLike, what: str) -> List[float]:
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise InvalidInputError(f"{what}: not an array of numbers ({e})") from None
    if a.ndim != 1:
        raise InvalidInputError(f"{what}: shape {a.shape}, expected one dimension")
    return [float(v) for v in a]


def _matrix(x: npt.ArrayLike, what: str) -> npt.NDArray[np.float64]:
    try:
        a = np.ascontiguousarray(x, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise InvalidInputError(f"{what}: not an array of numbers ({e})") from None
    if a.ndim != 2:
        raise InvalidInputError(f"{what}: shape {a.shape}, expected two dimensions")
    return a
