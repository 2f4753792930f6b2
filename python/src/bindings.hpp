#pragma once
// The parts of recal._recal, one function per area (bind_<area>.cpp), and the objects they share.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>

#include "recal/core/calibration.hpp"
#include "recal/core/image.hpp"

namespace recal::python {

/// recal.Calibration: a calibration and the file it was read from (empty when made in Python). The file tells a
/// reference built from it whether a recalibration replaced that file before (calibration_lineage.hpp).
struct CalibrationObject {
  Calibration value;
  std::string file;
};

/// Raw depth as float32 metres, NaN where `calibration` says there is no measurement.
pybind11::array_t<float> depth_in_metres(const Image<std::uint16_t>& raw, const Calibration& calibration);

void bind_core(pybind11::module_& m);          // Calibration, Frame, PointCloud files, depth helpers
void bind_recording(pybind11::module_& m);     // Recording, RecordingWriter
void bind_registration(pybind11::module_& m);  // register, RegistrationResult
void bind_pipeline(pybind11::module_& m);      // Reference, Recalibrator, BumpMonitor and their results
void bind_sim(pybind11::module_& m);           // simulate

}  // namespace recal::python
