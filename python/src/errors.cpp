#include "errors.hpp"

#include "recal/core/error.hpp"

namespace recal::python {
namespace {

namespace py = pybind11;

// Owned by the module for the life of the process (exception classes are never unloaded).
PyObject* g_bad_input = nullptr;
PyObject* g_usage = nullptr;
PyObject* g_runtime = nullptr;

PyObject* new_exception(py::module_& m, const char* name, const char* doc, const py::tuple& bases) {
  const std::string qualified = std::string("recal.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr);
  if (type == nullptr) throw py::error_already_set();
  m.add_object(name, py::handle(type));
  return type;
}

void raise(const Error& e) {
  PyObject* type = e.kind() == ErrorKind::kUsage ? g_usage : e.kind() == ErrorKind::kRuntime ? g_runtime : g_bad_input;
  py::object instance = py::reinterpret_borrow<py::object>(type)(e.what());
  instance.attr("kind") = e.kind() == ErrorKind::kUsage ? "usage" : e.kind() == ErrorKind::kRuntime ? "runtime"
                                                                                                    : "bad_input";
  instance.attr("file") = e.file().empty() ? py::none() : py::object(py::str(e.file()));
  PyErr_SetObject(type, instance.ptr());
}

}  // namespace

void bind_errors(py::module_& m) {
  PyObject* base = new_exception(m, "Error",
                                 "Base of every error recal raises, with the library's message ('[recal] file: what').\n"
                                 "Attributes: kind ('bad_input', 'usage', 'runtime') and file (or None).",
                                 py::make_tuple(py::handle(PyExc_Exception)));
  g_bad_input = new_exception(m, "BadInputError",
                              "A file or value given is malformed, missing or inconsistent (also a ValueError).",
                              py::make_tuple(py::handle(base), py::handle(PyExc_ValueError)));
  g_usage = new_exception(m, "UsageError", "Arguments that cannot work together (also a ValueError).",
                          py::make_tuple(py::handle(base), py::handle(PyExc_ValueError)));
  g_runtime = new_exception(m, "RuntimeFailure",
                            "The environment failed: a write failed, a disk is full (also a RuntimeError).",
                            py::make_tuple(py::handle(base), py::handle(PyExc_RuntimeError)));
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      raise(e);
    }
  });
}

}  // namespace recal::python
