// The Python module's parts, one per concept; module.cpp calls each once. The C++ API stays the
// single source of truth: these files only translate types (Eigen <-> numpy, std::array <->
// numpy, config structs <-> attribute objects) and never reimplement an algorithm.
#pragma once

#include <array>
#include <cstddef>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

namespace armscye::python {

namespace py = pybind11;

/// Arm model, posture estimator, dressing coordinate, impedance and optimal stretch.
void bindControllers(py::module_& m);
/// GMM fit/predict, GMR (batched over N x D arrays), TP-GMM, policies.
void bindModels(py::module_& m);
/// Scenarios, episodes (run, step, read state, render) and the learning environment's core.
void bindEpisode(py::module_& m);

/// A copy of a fixed-size array as a 1-D numpy array.
template <std::size_t N>
py::array_t<double> toNumpy(const std::array<double, N>& a) {
  py::array_t<double> out(static_cast<py::ssize_t>(N));
  std::copy(a.begin(), a.end(), out.mutable_data());
  return out;
}

/// Fills a fixed-size array from a 1-D array of exactly N numbers; throws ValueError otherwise.
template <std::size_t N>
std::array<double, N> fromNumpy(const py::array_t<double, py::array::forcecast>& a,
                                const char* name) {
  if (a.ndim() != 1 || a.shape(0) != static_cast<py::ssize_t>(N))
    throw py::value_error(std::string(name) + ": expected " + std::to_string(N) + " numbers");
  std::array<double, N> out{};
  std::copy(a.data(), a.data() + N, out.begin());
  return out;
}

}  // namespace armscye::python
