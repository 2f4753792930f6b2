#pragma once
// recal::Error as Python exceptions: recal.Error, and by kind recal.BadInputError and recal.UsageError (both also
// ValueError) and recal.RuntimeFailure (also RuntimeError), each with the library's message and the attributes
// `kind` ("bad_input", "usage", "runtime") and `file` (the file the message names, or None).

#include <pybind11/pybind11.h>

namespace recal::python {

/// Creates the exception classes in `m` and registers the translator of recal::Error.
void bind_errors(pybind11::module_& m);

}  // namespace recal::python
