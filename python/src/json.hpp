#pragma once
// nlohmann::json values as Python objects, as `recal ... --json` prints them: numbers JSON cannot hold (NaN,
// infinity) become None, as they print as null.

#include <pybind11/pybind11.h>

#include <nlohmann/json.hpp>

namespace recal::python {

pybind11::object to_python(const nlohmann::json& value);

}  // namespace recal::python
