"""recal: markerless recalibration of a fixed depth + IR camera's extrinsic, with an honest verdict.

Register point clouds (numpy arrays in, numpy arrays out), read recordings and calibrations, simulate a work
cell, recalibrate a bumped camera and watch a stream for bumps. Metres and radians throughout; degrees only in
names that end in ``_deg``; ``T_a_b`` maps frame-b coordinates into frame a.

    import numpy as np, recal
    result = recal.register(source_points, target_points, method="nicp", max_correspondence_distance=0.05)
    print(result.status, result.T_target_source, result.covariance)

Errors raise subclasses of ``recal.Error`` with the library's message: ``recal.BadInputError`` and
``recal.UsageError`` (both ``ValueError``), ``recal.RuntimeFailure`` (a ``RuntimeError``).
"""

from ._recal import (
    BadInputError,
    BumpMonitor,
    Calibration,
    DegenerateDirection,
    Error,
    Frame,
    MonitorObservation,
    PointCloud,
    RecalibrationResult,
    Recalibrator,
    Recording,
    RecordingWriter,
    Reference,
    RegistrationResult,
    RuntimeFailure,
    Scenario,
    SimulatedRecording,
    UsageError,
    __version__,
    backproject,
    depth_m,
    read_point_cloud,
    register,
    scenario_help,
    scenario_names,
    simulate,
    write_point_cloud,
)

__all__ = [
    "BadInputError",
    "BumpMonitor",
    "Calibration",
    "DegenerateDirection",
    "Error",
    "Frame",
    "MonitorObservation",
    "PointCloud",
    "RecalibrationResult",
    "Recalibrator",
    "Recording",
    "RecordingWriter",
    "Reference",
    "RegistrationResult",
    "RuntimeFailure",
    "Scenario",
    "SimulatedRecording",
    "UsageError",
    "backproject",
    "depth_m",
    "read_point_cloud",
    "register",
    "scenario_help",
    "scenario_names",
    "simulate",
    "write_point_cloud",
]
