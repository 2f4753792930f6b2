# Type stubs of the recal module (recal._recal, pybind11). Units: metres, radians; degrees only in names ending in
# _deg. T_a_b maps frame-b coordinates into frame a. tests/python/test_stubs.py keeps these in step with the module.
from typing import Any, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
Matrix4 = npt.NDArray[np.float64]

class Error(Exception):
    """Base of every error recal raises, with the library's message ('[recal] file: what')."""

    kind: str  # 'bad_input', 'usage', 'runtime'
    file: Optional[str]

class BadInputError(Error, ValueError): ...
class UsageError(Error, ValueError): ...
class RuntimeFailure(Error, RuntimeError): ...

class Calibration:
    """The camera model and extrinsic of one depth + IR camera (calibration.json)."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    depth_scale_m: float
    invalid_depth_values: List[int]
    depth_range_m: Optional[Tuple[float, float]]
    T_world_camera: Matrix4
    workspace_world: Optional[Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]]
    keypoint_detector: Optional[str]
    tolerance: Optional[Tuple[float, float]]
    parent_frame: str
    child_frame: str
    def __init__(
        self,
        width: int,
        height: int,
        fx: float,
        fy: float,
        cx: float,
        cy: float,
        *,
        depth_scale_m: float = 0.001,
        T_world_camera: Optional[ArrayLike] = None,
        invalid_depth_values: Optional[Sequence[int]] = None,
        depth_range_m: Optional[Tuple[float, float]] = None,
        workspace_world: Optional[Tuple[ArrayLike, ArrayLike]] = None,
        distortion: Optional[Dict[str, float]] = None,
        parent_frame: Optional[str] = None,
        child_frame: Optional[str] = None,
    ) -> None: ...
    @staticmethod
    def load(path: str) -> Calibration: ...
    def save(self, path: str) -> None: ...
    @staticmethod
    def from_dict(calibration: Dict[str, Any], context: str = "calibration") -> Calibration: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def validate(self) -> None: ...
    def copy(self) -> Calibration: ...
    @property
    def file(self) -> Optional[str]: ...
    @property
    def K(self) -> npt.NDArray[np.float64]: ...
    @property
    def distortion(self) -> Dict[str, Any]: ...
    @property
    def reference(self) -> Optional[Dict[str, Any]]: ...
    @property
    def recalibration(self) -> Optional[Dict[str, Any]]: ...

class Frame:
    """One capture; depth, ir and color are views of the frame's own pixels."""

    index: int
    timestamp_s: float
    def __init__(
        self,
        depth: ArrayLike,
        ir: Optional[ArrayLike] = None,
        color: Optional[ArrayLike] = None,
        *,
        index: int = 0,
        timestamp_s: float = 0.0,
    ) -> None: ...
    @property
    def depth(self) -> npt.NDArray[np.uint16]: ...
    @property
    def ir(self) -> Optional[npt.NDArray[np.uint16]]: ...
    @property
    def color(self) -> Optional[npt.NDArray[np.uint8]]: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    def checksum(self) -> str: ...

class PointCloud:
    """Points [m] with optional attributes, as read from a PCD or PLY file (views, no copy)."""

    @property
    def points(self) -> npt.NDArray[np.float32]: ...
    @property
    def normals(self) -> Optional[npt.NDArray[np.float32]]: ...
    @property
    def colors(self) -> Optional[npt.NDArray[np.uint8]]: ...
    @property
    def intensities(self) -> Optional[npt.NDArray[np.float32]]: ...
    def __len__(self) -> int: ...

def read_point_cloud(path: str) -> PointCloud: ...
def write_point_cloud(path: str, points: ArrayLike, normals: Optional[ArrayLike] = None) -> None: ...
def depth_m(depth: ArrayLike, calibration: Calibration) -> npt.NDArray[np.float32]: ...
def backproject(
    depth: ArrayLike, calibration: Calibration, T: Optional[ArrayLike] = None
) -> npt.NDArray[np.float32]: ...

class Recording:
    """A recording directory (format v1); frames are read on demand."""

    def __init__(self, path: str, calibration: Optional[Calibration] = None) -> None: ...
    @property
    def path(self) -> str: ...
    @property
    def calibration(self) -> Calibration: ...
    @property
    def frame_indices(self) -> List[int]: ...
    @property
    def has_ir(self) -> bool: ...
    @property
    def has_color(self) -> bool: ...
    @property
    def ground_truth(self) -> Optional[Dict[int, Matrix4]]: ...
    def __len__(self) -> int: ...
    def __iter__(self) -> Iterator[Frame]: ...
    def read_frame(self, index: int) -> Frame: ...
    def read_depth_m(self, index: int) -> npt.NDArray[np.float32]: ...
    def refresh(self) -> int: ...

class RecordingWriter:
    def __init__(self, path: str, calibration: Calibration) -> None: ...
    @property
    def path(self) -> str: ...
    def write_frame(self, frame: Frame) -> None: ...

class DegenerateDirection:
    @property
    def relative_eigenvalue(self) -> float: ...
    @property
    def rotation_axis(self) -> npt.NDArray[np.float64]: ...
    @property
    def translation(self) -> npt.NDArray[np.float64]: ...
    @property
    def rotation_share(self) -> float: ...
    @property
    def description(self) -> str: ...

class RegistrationResult:
    """xi = [rx, ry, rz, tx, ty, tz] ([rad], [m]) about the target frame's origin, T <- exp(xi) T."""

    @property
    def T_target_source(self) -> Matrix4: ...
    @property
    def status(self) -> str: ...
    @property
    def converged(self) -> bool: ...
    @property
    def criterion(self) -> str: ...
    @property
    def iterations(self) -> int: ...
    @property
    def num_source_points(self) -> int: ...
    @property
    def num_correspondences(self) -> int: ...
    @property
    def num_inliers(self) -> int: ...
    @property
    def fitness(self) -> float: ...
    @property
    def inlier_rmse(self) -> float: ...
    @property
    def mse(self) -> float: ...
    @property
    def covariance(self) -> npt.NDArray[np.float64]: ...
    @property
    def hessian(self) -> npt.NDArray[np.float64]: ...
    @property
    def gradient(self) -> npt.NDArray[np.float64]: ...
    @property
    def final_cost(self) -> float: ...
    @property
    def residual_variance(self) -> float: ...
    @property
    def degenerate_directions(self) -> List[DegenerateDirection]: ...
    @property
    def degenerate_dofs(self) -> int: ...
    @property
    def relative_eigenvalues(self) -> npt.NDArray[np.float64]: ...
    @property
    def condition_number(self) -> float: ...
    @property
    def time_ms(self) -> float: ...

def register(
    source: ArrayLike,
    target: ArrayLike,
    method: str = "nicp",
    init: Optional[ArrayLike] = None,
    max_correspondence_distance: float = 0.05,
    *,
    source_normals: Optional[ArrayLike] = None,
    target_normals: Optional[ArrayLike] = None,
    max_iterations: int = 50,
    kernel: Optional[str] = None,
    kernel_scale: Optional[float] = None,
    voxel_size: float = 0.0,
    mutual: bool = False,
    ndt_resolution: Union[float, Sequence[float]] = 0.1,
    translation_epsilon: float = 1e-5,
    rotation_epsilon_deg: float = 1e-3,
    estimate_normals: bool = True,
    normal_neighbors: int = 20,
    degeneracy_threshold: float = 1e-2,
    num_threads: int = 1,
) -> RegistrationResult:
    """Registers source onto target: T_target_source with target ~ T_target_source @ source."""

class _JsonResult:
    """The fields of the CLI's --json output, as attributes and keys."""

    def to_dict(self) -> Dict[str, Any]: ...
    def keys(self) -> Any: ...
    def __getitem__(self, key: str) -> Any: ...
    def __contains__(self, key: str) -> bool: ...
    def __getattr__(self, key: str) -> Any: ...

class RecalibrationResult(_JsonResult):
    status: str  # 'accepted' or 'rejected'
    reason: str
    explanation: str
    next_step: Optional[str]
    mode: str
    unchanged: bool
    translation_change_m: float
    rotation_change_deg: float
    confidence: Dict[str, Any]
    coarse: Dict[str, Any]
    fine: Dict[str, Any]
    timings_ms: Dict[str, Any]
    @property
    def accepted(self) -> bool: ...
    @property
    def T_world_camera(self) -> Matrix4: ...
    @property
    def T_reference_current(self) -> Matrix4: ...
    @property
    def registration(self) -> RegistrationResult: ...

class MonitorObservation(_JsonResult):
    frame: int
    state: str  # 'static', 'suspect', 'moved', 'settled', 'occluded'
    moved: bool
    event: bool
    translation_m: float
    rotation_deg: float
    z_score: float
    samples: int
    time_ms: float

class Reference:
    def __init__(
        self,
        depth: ArrayLike,
        ir: Optional[ArrayLike],
        calibration: Calibration,
        *,
        detector: Optional[str] = None,
        keypoints: bool = True,
        reference_recaptured: bool = False,
        num_threads: int = 1,
    ) -> None: ...
    @staticmethod
    def from_recording(
        path: str,
        calibration: Optional[Calibration] = None,
        *,
        frames: int = 5,
        detector: Optional[str] = None,
        keypoints: bool = True,
        reference_recaptured: bool = False,
        num_threads: int = 1,
    ) -> Reference: ...
    @property
    def calibration(self) -> Calibration: ...
    @property
    def recording(self) -> str: ...
    @property
    def depth(self) -> npt.NDArray[np.uint16]: ...
    @property
    def median_depth_m(self) -> float: ...
    @property
    def has_keypoints(self) -> bool: ...
    @property
    def workspace_pixels(self) -> int: ...

class Recalibrator:
    def __init__(
        self,
        reference_depth: Union[ArrayLike, Reference],
        reference_ir: Optional[ArrayLike] = None,
        calibration: Optional[Calibration] = None,
        *,
        mode: str = "auto",
        method: str = "nicp",
        keypoints: bool = True,
        init: Optional[ArrayLike] = None,
        gravity: Optional[ArrayLike] = None,
        tolerance_m: Optional[float] = None,
        tolerance_deg: Optional[float] = None,
        detector: Optional[str] = None,
        reference_recaptured: bool = False,
        num_threads: int = 1,
    ) -> None: ...
    @staticmethod
    def from_recording(
        path: str,
        calibration: Optional[Calibration] = None,
        *,
        frames: int = 5,
        mode: str = "auto",
        method: str = "nicp",
        keypoints: bool = True,
        init: Optional[ArrayLike] = None,
        gravity: Optional[ArrayLike] = None,
        tolerance_m: Optional[float] = None,
        tolerance_deg: Optional[float] = None,
        detector: Optional[str] = None,
        reference_recaptured: bool = False,
        num_threads: int = 1,
    ) -> Recalibrator: ...
    @property
    def reference(self) -> Reference: ...
    @property
    def calibration(self) -> Calibration: ...
    def recalibrate(
        self, depth: ArrayLike, ir: Optional[ArrayLike] = None, *, index: int = 0
    ) -> RecalibrationResult: ...
    def updated_calibration(
        self, result: RecalibrationResult, *, current_recording: str = ""
    ) -> Calibration: ...
    def write_calibration(
        self, result: RecalibrationResult, path: str, *, current_recording: str = ""
    ) -> Optional[str]: ...

class BumpMonitor:
    def __init__(
        self,
        reference_depth: Union[ArrayLike, Reference],
        reference_ir: Optional[ArrayLike] = None,
        calibration: Optional[Calibration] = None,
        *,
        stride: int = 6,
        min_translation_m: float = 0.001,
        min_rotation_deg: float = 0.05,
        significance: float = 6.0,
        confirm_frames: int = 2,
        quiet_frames: int = 2,
        reference_recaptured: bool = False,
    ) -> None: ...
    def observe(
        self, depth: ArrayLike, ir: Optional[ArrayLike] = None, *, index: Optional[int] = None
    ) -> MonitorObservation: ...
    def reset(self) -> None: ...
    @property
    def samples(self) -> int: ...
    @property
    def reference(self) -> Reference: ...

class SimulatedRecording:
    @property
    def calibration(self) -> Calibration: ...
    @property
    def frames(self) -> List[Frame]: ...
    @property
    def truth(self) -> List[Matrix4]: ...
    @property
    def people_masks(self) -> List[npt.NDArray[np.uint8]]: ...
    def __len__(self) -> int: ...

class Scenario:
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def reference(self) -> SimulatedRecording: ...
    @property
    def current(self) -> SimulatedRecording: ...
    @property
    def T_reference_current(self) -> Matrix4: ...
    @property
    def settings(self) -> Dict[str, Any]: ...

def scenario_names() -> List[str]: ...
def scenario_help() -> str: ...
def simulate(
    scenario: str,
    variant: str = "",
    *,
    seed: int = 1,
    frames: int = 1,
    scene: Optional[str] = None,
    scene_seed: int = 0,
    out: Optional[str] = None,
    sequence: bool = False,
    num_threads: int = 1,
) -> Scenario: ...
