// recal._recal: the Python module (imported as `recal`; python/recal/__init__.py re-exports it).
#include "bindings.hpp"
#include "errors.hpp"

PYBIND11_MODULE(_recal, m) {
  m.doc() = "recal: markerless recalibration of a fixed depth + IR camera's extrinsic by point-cloud registration, "
            "with a verdict on whether the new pose can be trusted. Metres and radians; degrees only in names "
            "ending in _deg; T_a_b maps frame-b coordinates into frame a.";
  m.attr("__version__") = "0.1.0";
  recal::python::bind_errors(m);
  recal::python::bind_core(m);
  recal::python::bind_recording(m);
  recal::python::bind_registration(m);
  recal::python::bind_pipeline(m);
  recal::python::bind_sim(m);
}
