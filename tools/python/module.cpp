// The compiled part of the `armscye` Python package (armscye/_armscye*.so); the package's
// __init__.py re-exports it beside the pure-Python environment (env.py).
#include <pybind11/pybind11.h>

#include "engine/io/errors.hpp"
#include "tools/python/bindings.hpp"

PYBIND11_MODULE(_armscye, m) {
  namespace py = pybind11;
  m.doc() = "armscye: the dressing twin and its controllers (C++ core)";
  // The project's error types keep their messages (file, line or key, what was expected).
  // A bad input is a ValueError to Python code; a set-up that cannot be built a RuntimeError.
  py::register_exception<armscye::InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<armscye::SetupError>(m, "SetupError", PyExc_RuntimeError);
  // The source tree the module was built from: its assets/ (scenarios, policies) are found there,
  // as the C++ programs find them.
  m.attr("SOURCE_DIR") = ARMSCYE_SOURCE_DIR;
  armscye::python::bindControllers(m);
  armscye::python::bindModels(m);
  armscye::python::bindEpisode(m);
}
