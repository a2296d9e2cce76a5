"""forceflow: transition stability of enveloped objects under constant joint torques.

When a multi-fingered hand holds constant joint torques and the object slides along the links
toward the palm, where is the object guaranteed to go? This package wraps the Rust crate
``forceflow``: hands from URDF, objects, enveloping postures, the wrench set Phi, Theorem 1's
sliding test, force-flow diagrams, and ``score_grasps`` for grasp datasets. See
``docs/python.md`` for the whole API and the status codes.
"""

from __future__ import annotations

import json
from typing import Any, Dict, Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

from . import _forceflow
from ._errors import (
    FileError,
    ForceflowError,
    InternalError,
    InvalidInputError,
    MeshError,
    MeshFileNotFoundError,
    MissingFileError,
    NumericalError,
    PenetrationError,
    TooLargeError,
    UrdfError,
)
from ._forceflow import (
    Diagram,
    Hand,
    Object,
    Outside,
    Phi,
    Posture,
    envelop,
    force_flow,
    paper_figure,
    posture_at,
    sliding_test,
)

__all__ = [
    "STATUS",
    "Diagram",
    "FileError",
    "ForceflowError",
    "Hand",
    "InternalError",
    "InvalidInputError",
    "MeshError",
    "MeshFileNotFoundError",
    "MissingFileError",
    "NumericalError",
    "Object",
    "Outside",
    "PenetrationError",
    "Phi",
    "Posture",
    "TooLargeError",
    "UrdfError",
    "dataset",
    "envelop",
    "force_flow",
    "paper_figure",
    "paper_torques",
    "phi_extremes",
    "posture_at",
    "project",
    "score_grasps",
    "sliding_test",
    "synthesize",
    "transition_report",
]

#: The status codes of ``score_grasps`` (per grasp) and ``sliding_test`` (per axis).
#: Written once, in Rust (``STATUS_NAMES`` of the native module).
STATUS: Dict[str, int] = {name: code for code, name in enumerate(_forceflow.STATUS_NAMES)}


def phi_extremes(snapshot_json: str) -> Dict[str, Any]:
    """Phi's twelve axis extremes of a snapshot (JSON text): the ``phi_extremes`` tool's
    JSON as a dict (``status``, ``force_min``, ``force_max``, ``moment_min``, ``moment_max``;
    ``None`` for an infinite side)."""
    result: Dict[str, Any] = json.loads(_forceflow.phi_extremes_json(snapshot_json))
    return result


def project(snapshot_json: str, axes: str = "fx,fz") -> Dict[str, Any]:
    """Phi's exact projection onto two or three of fx, fy, fz, mx, my, mz (``"fx,fz"``): the
    ``phi_projection`` tool's JSON as a dict (vertices, facets, measure, ...)."""
    result: Dict[str, Any] = json.loads(_forceflow.project_json(snapshot_json, axes))
    return result


def transition_report(
    hand: Hand,
    obj: Object,
    pipe: Mapping[str, Any],
    torques: npt.ArrayLike,
    mu: Optional[float] = None,
    edges: int = 8,
    cone: str = "inscribed",
    sections: int = 9,
    rings: int = 3,
    angles: int = 16,
    tip_contacts: bool = False,
    gradients: bool = False,
) -> Dict[str, Any]:
    """Transition stability (Definition 2) of one virtual pipe under ``torques`` (one per
    actuator, N m). ``pipe`` is ``{"base": (x, y, z), "radius": r, "z_range": (a, b)}`` with
    optional ``"axis"`` (default ``(0, 0, 1)``) and ``"goal"`` (+1 or -1 along the axis).
    Returns the report of docs/formats.md as a dict: ``stable``, ``condition_i`` and
    ``condition_ii`` (``pass``, ``samples``, ``worst_margin``, ``worst_at``), ``excluded``.

    With ``gradients=True`` also ``worst_margin_gradient``: the worst margin
    over both conditions (``margin``, N), where (``at``, ``condition``), its derivative with
    respect to the torques (``torques``, a numpy array in actuator order, 0 for a held
    actuator) and ``differentiable`` (False at a tie between samples or orientations, or a
    degenerate optimum: then one element of the generalized gradient); or None with
    ``worst_margin_gradient_reason`` when the pipe has no worst margin (a sample outside U_G or
    without equilibrium). The pipe's samples are closed a second time for it."""
    result: Dict[str, Any] = json.loads(
        _forceflow.transition_report_json(
            hand,
            obj,
            dict(pipe),
            torques,
            mu,
            edges,
            cone,
            sections,
            rings,
            angles,
            tip_contacts,
            gradients,
        )
    )
    g = result.get("worst_margin_gradient")
    if g is not None:
        g["torques"] = np.asarray(g["torques"], dtype=float)
    return result


def synthesize(
    hand: Hand,
    obj: Object,
    pipes: Sequence[Mapping[str, Any]],
    lower: Optional[npt.ArrayLike] = None,
    upper: Optional[npt.ArrayLike] = None,
    shared: bool = False,
    mu: Optional[float] = None,
    edges: int = 8,
    cone: str = "inscribed",
    sections: int = 9,
    rings: int = 3,
    angles: int = 16,
    tip_contacts: bool = False,
    prove: bool = True,
    tolerance: float = 1e-3,
    max_boxes: int = 200_000,
    seed: int = 1,
) -> Dict[str, Any]:
    """The torque command in the box ``[lower, upper]`` (one bound per actuator; with
    ``shared``, one per joint of a finger, every finger commanded alike) whose worst margin
    over the candidate ``pipes`` is largest. A multistart search, then with ``prove`` a
    branch and bound whose ``upper_bound`` is proven over the box, the candidates and their
    samples (``proven`` when the gap closed below ``tolerance`` N). Without ``lower`` and
    ``upper`` the box is the hand file's own (``hand.torque_ranges``: an MJCF actuator's
    ``forcerange``), which every actuator must then state. Returns the ``synthesis_*.json``
    report as a dict, with ``pipe`` the index of the best candidate."""
    if lower is None or upper is None:
        ranges = hand.torque_ranges
        if lower is not None or upper is not None or shared or not ranges or any(r is None for r in ranges):
            raise InvalidInputError(
                "synthesize: give lower and upper, or neither with a hand whose file states every "
                "actuator's torque range (hand.torque_ranges; not with shared)"
            )
        lower = [r[0] for r in ranges if r is not None]
        upper = [r[1] for r in ranges if r is not None]
    lo = [float(x) for x in np.asarray(lower, dtype=np.float64).ravel()]
    hi = [float(x) for x in np.asarray(upper, dtype=np.float64).ravel()]
    result: Dict[str, Any] = json.loads(
        _forceflow.synthesize_json(
            hand, obj, [dict(p) for p in pipes], lo, hi, shared, mu, edges, cone, sections, rings,
            angles, tip_contacts, prove, tolerance, max_boxes, seed,
        )
    )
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
    errors: bool = False,
    torque_tolerance: Optional[Union[float, Sequence[float]]] = None,
    gradients: Sequence[str] = (),
) -> Dict[str, Any]:
    """Theorem 1 for ``N`` grasps at once, on all cores with the GIL released.

    ``object_index`` ``(N,)`` indexes ``objects``; ``poses`` ``(N, 6)`` is x, y, z, roll,
    pitch, yaw of the object in the hand frame; ``angles`` and ``torques`` are ``(N,
    actuators)``. Returns ``status`` ``(N,)`` int8 (:data:`STATUS`), ``slides`` ``(N, k)``
    int8, ``min_min`` and ``max_max`` ``(N, k)`` float64 (NaN without a verdict) and
    ``contacts`` ``(N,)`` int32, ``k = len(axes)``. A bad row is a code in its row (a
    nearest-point proof that failed is ``undetermined``, never a posture without the
    contact); with ``errors=True`` the list ``errors`` holds each row's reason (empty for
    ``ok``). The inputs are copied before the GIL is released; the result is the same for any
    ``threads``. ``torque_tolerance`` (a fraction of each torque such as ``0.05``, or one N m
    value per actuator) makes each row's verdict hold for every command in the box around its
    torques; a row whose box holds a command without equilibrium is ``no_equilibrium``.
    With ``gradients`` naming any of ``"torques"``, ``"pose"``, ``"angles"`` (for example
    ``gradients=("torques", "pose", "angles")``) also, for each named, ``d_min_min_d_torques``
    and ``d_max_max_d_torques`` ``(N, k, actuators)`` (a held actuator's column 0),
    ``d_min_min_d_pose`` and ``d_max_max_d_pose`` ``(N, k, 6)`` (position, then a rotation
    vector about the hand-frame axes through the object's origin), ``d_min_min_d_angles`` and
    ``d_max_max_d_angles`` ``(N, k, actuators)`` at the row's angles, and ``differentiable``
    ``(N, k)`` bool (of every derivative computed); NaN where a value has no
    derivative (no verdict, pose and angles of shapes other
    than spheres, solids of revolution, hulls and meshes on capsule links and spheres on solid
    links).
    """
    index = np.ascontiguousarray(object_index, dtype=np.int64)
    if index.ndim != 1:
        raise InvalidInputError(f"object_index: shape {index.shape}, expected (N,)")
    wanted = (gradients,) if isinstance(gradients, str) else tuple(gradients)
    unknown = [g for g in wanted if g not in ("torques", "pose", "angles")]
    if unknown:
        raise InvalidInputError(f"gradients: {unknown} (any of 'torques', 'pose', 'angles')")
    out: Dict[str, Any] = _forceflow.score_grasps(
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
        errors,
        torque_tolerance,
        bool(wanted),
    )
    for name in ("torques", "pose", "angles"):
        if name not in wanted:
            for value in ("min_min", "max_max"):
                out.pop(f"d_{value}_d_{name}", None)
    return out


def _matrix(x: npt.ArrayLike, what: str) -> npt.NDArray[np.float64]:
    try:
        a = np.ascontiguousarray(x, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise InvalidInputError(f"{what}: not an array of numbers ({e})") from None
    if a.ndim != 2:
        raise InvalidInputError(f"{what}: shape {a.shape}, expected two dimensions")
    return a


from . import dataset  # noqa: E402  (grasp datasets, Ray Data; uses the names above)
