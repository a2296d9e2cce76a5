"""Type stubs of the native module (``forceflow._forceflow``)."""

from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

Vec3 = Union[Sequence[float], npt.NDArray[np.float64]]

class Hand:
    @staticmethod
    def from_urdf(
        path: str,
        palm: Optional[str] = None,
        palm_normal: Optional[Vec3] = None,
        mesh_dir: Optional[str] = None,
        packages: Optional[Mapping[str, str]] = None,
    ) -> Hand: ...
    @staticmethod
    def paper() -> Hand: ...
    @staticmethod
    def from_mjcf(
        path: str,
        palm: Optional[str] = None,
        palm_normal: Optional[Sequence[float]] = None,
        mesh_dir: Optional[str] = None,
    ) -> Hand: ...
    @staticmethod
    def from_mjcf_text(
        text: str,
        directory: Optional[str] = None,
        palm: Optional[str] = None,
        palm_normal: Optional[Sequence[float]] = None,
        name: Optional[str] = None,
    ) -> Hand: ...
    @staticmethod
    def from_mujoco(model: Any, palm: Optional[str] = None, palm_normal: Optional[Sequence[float]] = None) -> Hand: ...
    def with_held(self, held: Mapping[str, float]) -> Hand: ...
    def with_limit_reactions(self, on: bool) -> Hand: ...
    @property
    def limit_reactions(self) -> bool: ...
    @property
    def actuator_names(self) -> List[str]: ...
    @property
    def actuator_joint_names(self) -> List[List[str]]: ...
    @property
    def actuator_ratios(self) -> List[List[float]]: ...
    @property
    def actuator_gains(self) -> List[float]: ...
    @property
    def finger_joint_names(self) -> List[List[str]]: ...
    def collision_parts(
        self,
    ) -> List[Tuple[Optional[int], Optional[int], str, List[List[float]], List[float], List[List[float]]]]: ...
    @property
    def joint_limits(self) -> List[List[Tuple[float, float]]]: ...
    @property
    def tendon_names(self) -> List[str]: ...
    @property
    def torque_ranges(self) -> List[Optional[Tuple[float, float]]]: ...
    @property
    def coupled(self) -> bool: ...
    @property
    def palm(self) -> Tuple[List[float], List[float]]: ...

class Object:
    @staticmethod
    def sphere(
        radius: float, position: Vec3 = ..., rpy: Vec3 = ..., weight: Vec3 = ...
    ) -> Object: ...
    @staticmethod
    def tsuzumi(
        r: float,
        R: float = 0.2,
        h: float = 0.3,
        position: Vec3 = ...,
        rpy: Vec3 = ...,
        weight: Vec3 = ...,
    ) -> Object: ...
    @staticmethod
    def cylinder(
        radius: float, height: float, position: Vec3 = ..., rpy: Vec3 = ..., weight: Vec3 = ...
    ) -> Object: ...
    @staticmethod
    def mesh(
        path_or_vertices: Union[str, npt.ArrayLike],
        triangles: Optional[npt.ArrayLike] = None,
        position: Vec3 = ...,
        rpy: Vec3 = ...,
        weight: Vec3 = ...,
    ) -> Object: ...
    def at(self, position: Vec3, rpy: Vec3 = ...) -> Object: ...
    @property
    def position(self) -> List[float]: ...
    @property
    def weight(self) -> List[float]: ...
    @property
    def bounding_radius(self) -> float: ...

class Posture:
    @property
    def angles(self) -> npt.NDArray[np.float64]: ...
    @property
    def at_limit(self) -> List[Tuple[int, int, str]]: ...
    @property
    def joint_angles(self) -> List[List[float]]: ...
    @property
    def contacts(self) -> npt.NDArray[np.void]: ...
    @property
    def contact_count(self) -> int: ...
    def snapshot(
        self,
        torques: npt.ArrayLike,
        mu: Optional[float] = None,
        edges: int = 8,
        cone: str = "inscribed",
    ) -> str: ...
    def __bool__(self) -> bool: ...

class Outside:
    @property
    def reason(self) -> str: ...
    @property
    def code(self) -> str: ...
    def __bool__(self) -> bool: ...

class Phi:
    def __init__(
        self,
        posture: Posture,
        torques: npt.ArrayLike,
        mu: Optional[float] = None,
        edges: int = 8,
        cone: str = "inscribed",
    ) -> None: ...
    @staticmethod
    def from_snapshot(snapshot_json: str) -> Phi: ...
    def extremes(self) -> Dict[str, Any]: ...
    def extremes_json(self) -> str: ...
    def support(self, directions: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
    def support_status(self, directions: npt.NDArray[np.float64]) -> npt.NDArray[np.int8]: ...

class Diagram:
    def to_json(self) -> str: ...
    def svg(self) -> str: ...
    def _repr_svg_(self) -> str: ...
    def counts(self) -> Dict[str, int]: ...
    @property
    def n(self) -> int: ...

def envelop(hand: Hand, obj: Object, tip_contacts: bool = False) -> Union[Posture, Outside]: ...
def posture_at(
    hand: Hand,
    obj: Object,
    angles: Union[npt.ArrayLike, Mapping[str, float]],
    tolerance: Optional[float] = None,
) -> Posture: ...
def sliding_test(phis: Union[Phi, Iterable[Phi]], axes: str = "xyz", gradients: bool = False) -> Dict[str, Any]: ...
def force_flow(
    hand: Hand,
    obj: Object,
    plane: str = "xy",
    at: float = -0.22,
    range: Sequence[float] = ...,
    n: int = 40,
    torques: Optional[npt.ArrayLike] = None,
    mu: Optional[float] = None,
    edges: int = 8,
    cone: str = "inscribed",
    tip_contacts: bool = False,
    torque_tolerance: Optional[Union[float, Sequence[float]]] = None,
    robustness: bool = False,
) -> Diagram: ...
def paper_figure(name: str, n: int = 40) -> Diagram: ...
def phi_extremes_json(snapshot_json: str) -> str: ...
def project_json(snapshot_json: str, axes: str = "fx,fz") -> str: ...
def paper_torques() -> List[float]: ...
STATUS_NAMES: List[str]
def score_grasps(
    hand: Hand,
    objects: List[Object],
    object_index: npt.NDArray[np.int64],
    poses: npt.NDArray[np.float64],
    angles: npt.NDArray[np.float64],
    torques: npt.NDArray[np.float64],
    mu: Optional[float] = None,
    edges: int = 8,
    cone: str = "inscribed",
    axes: str = "xyz",
    tolerance: Optional[float] = None,
    threads: Optional[int] = None,
    errors: bool = False,
    torque_tolerance: Optional[Union[float, Sequence[float]]] = None,
    gradients: bool = False,
) -> Dict[str, Any]: ...
def transition_report_json(
    hand: Hand,
    obj: Object,
    pipe: Dict[str, Any],
    torques: npt.ArrayLike,
    mu: Optional[float],
    edges: int,
    cone: str,
    sections: int,
    rings: int,
    angles: int,
    tip_contacts: bool,
    gradients: bool = False,
) -> str: ...
def synthesize_json(
    hand: Hand,
    obj: Object,
    pipes: List[Dict[str, Any]],
    lower: List[float],
    upper: List[float],
    shared: bool,
    mu: Optional[float],
    edges: int,
    cone: str,
    sections: int,
    rings: int,
    angles: int,
    tip_contacts: bool,
    prove: bool,
    tolerance: float,
    max_boxes: int,
    seed: int,
) -> str: ...
