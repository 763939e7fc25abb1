// The compiled part of the `armscye` Python package (armscye/_armscye*.so); the package's
// __init__.py re-exports it beside the pure-Python environment (env.py).
#include <pybind11/pybind11.h>

#include "engine/io/asset_dir.hpp"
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
  // The C++ side finds its assets as the programs do (ARMSCYE_ASSET_DIR, an installation beside
  // the running program); the interpreter is no armscye program, so fall back to the source's.
  try {
    (void)armscye::assetDir();
  } catch (const armscye::InputError&) {
    armscye::setAssetDir(std::string(ARMSCYE_SOURCE_DIR) + "/assets");
  }
  m.def(
      "asset_dir", [] { return armscye::assetDir().string(); },
      "the shipped assets' folder the C++ side uses");
  armscye::python::bindControllers(m);
  armscye::python::bindModels(m);
  armscye::python::bindEpisode(m);
}
