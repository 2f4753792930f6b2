#pragma once
// numpy arrays in and out of the bindings: checked conversions of what Python passes (shape, dtype, finite values),
// each raising recal::Error (recal.BadInputError in Python) that names the argument; and arrays that hand C++ data
// to Python without a copy (a view of an object Python owns, or a buffer the array itself keeps alive).

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "recal/core/image.hpp"

namespace recal::python {

namespace py = pybind11;

/// An (N, 3) array of float32 or float64 with finite values as single-precision points (the library's layout: one
/// copy, at float32 a memcpy-sized loop). N >= 1 unless allow_empty.
std::vector<Eigen::Vector3f> points_from(const py::handle& array, const std::string& name, bool allow_empty = false);
/// As points_from, for normals: the same N as the points, each of unit length within 1e-3.
std::vector<Eigen::Vector3f> normals_from(const py::handle& array, const std::string& name, std::size_t count);
/// A 4x4 array-like of finite numbers that is a rigid transform (rotation orthonormal within 1e-6, det +1, last row
/// 0 0 0 1).
Eigen::Isometry3d pose_from(const py::handle& matrix, const std::string& name);
/// A 3-vector of finite numbers.
Eigen::Vector3d vector3_from(const py::handle& vector, const std::string& name);
/// An (H, W) uint16 array (raw depth or IR): copied into an image.
Image<std::uint16_t> image16_from(const py::handle& array, const std::string& name);
/// An (H, W, 3) uint8 array (colour registered to depth).
Image<Rgb8> color_from(const py::handle& array, const std::string& name);

/// A 4x4 float64 array (a copy: transforms are small).
py::array_t<double> to_numpy(const Eigen::Isometry3d& T);
/// A float64 array of the matrix's shape (a copy).
py::array_t<double> to_numpy(const Eigen::MatrixXd& M);
py::array_t<double> to_numpy(const Eigen::Vector3d& v);

/// A view of `pixels` (row-major, height x width [x channels]) that keeps `owner` alive: no copy.
template <typename T>
py::array_t<T> view(T* pixels, int height, int width, int channels, const py::handle& owner) {
  std::vector<py::ssize_t> shape = {height, width};
  if (channels > 1) shape.push_back(channels);
  return py::array_t<T>(shape, pixels, owner);
}

/// An array that takes over `data` (moved, no copy) and frees it when Python lets go of the array.
template <typename Element, typename T>
py::array_t<Element> adopt(std::vector<T>&& data, const std::vector<py::ssize_t>& shape) {
  static_assert(sizeof(T) % sizeof(Element) == 0, "T must be made of Elements");
  auto* owned = new std::vector<T>(std::move(data));
  py::capsule free_it(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<Element>(shape, reinterpret_cast<Element*>(owned->data()), free_it);
}

/// Points as an (N, 3) float32 array (moved, no copy).
py::array_t<float> adopt_points(std::vector<Eigen::Vector3f>&& points);

}  // namespace recal::python
