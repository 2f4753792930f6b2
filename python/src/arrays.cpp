#include "arrays.hpp"

#include <cmath>
#include <cstring>
#include <sstream>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"

namespace recal::python {
namespace {

std::string shape_text(const py::array& a) {
  std::ostringstream s;
  s << '(';
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s << (d ? ", " : "") << a.shape(d);
  s << (a.ndim() == 1 ? ",)" : ")");
  return s.str();
}

std::string dtype_text(const py::array& a) { return py::str(a.dtype()).cast<std::string>(); }

[[noreturn]] void refuse(const std::string& name, const std::string& problem) {
  throw Error(name + " " + problem, ErrorKind::kBadInput);
}

// Anything numpy can read as an array (a list of lists too); a str or None is not an array.
py::array as_array(const py::handle& object, const std::string& name, const std::string& expected) {
  if (object.is_none() || py::isinstance<py::str>(object) || py::isinstance<py::bytes>(object)) {
    refuse(name, "must be " + expected + ", got " + py::str(py::type::of(object).attr("__name__")).cast<std::string>());
  }
  py::array a = py::array::ensure(object);  // null, with the Python error cleared, when numpy cannot read it
  if (!a) refuse(name, "must be " + expected + " (numpy could not read it as an array)");
  return a;
}

// `a` (of dtype T already) in C order: a view when it is, else a copy.
template <typename T>
py::array_t<T, py::array::c_style> contiguous(const py::array& a, const std::string& name) {
  auto values = py::array_t<T, py::array::c_style>::ensure(a);
  if (!values) refuse(name, "could not be read as a contiguous array");
  return values;
}

char dtype_kind(const py::array& a) { return py::str(a.dtype().attr("kind")).cast<std::string>().at(0); }

// The array as contiguous float64 values, from any float or integer dtype numpy holds (bools and objects refused).
py::array_t<double, py::array::c_style> as_doubles(const py::array& a, const std::string& name,
                                                  const std::string& expected) {
  const char kind = dtype_kind(a);
  if (kind != 'f' && kind != 'i' && kind != 'u') refuse(name, "must be " + expected + ", got dtype " + dtype_text(a));
  auto values = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!values) refuse(name, "must be " + expected);
  return values;
}

}  // namespace

std::vector<Eigen::Vector3f> points_from(const py::handle& object, const std::string& name, bool allow_empty) {
  const std::string expected = "a float32 or float64 array of shape (N, 3)";
  const py::array a = as_array(object, name, expected);
  if (a.ndim() != 2 || a.shape(1) != 3) refuse(name, "must be " + expected + ", got shape " + shape_text(a));
  if (dtype_kind(a) != 'f' || (a.itemsize() != 4 && a.itemsize() != 8)) {
    refuse(name, "must be " + expected + ", got dtype " + dtype_text(a) + " (convert with .astype(numpy.float64))");
  }
  const auto n = static_cast<std::size_t>(a.shape(0));
  if (n == 0 && !allow_empty) refuse(name, "has no points");
  std::vector<Eigen::Vector3f> points(n);
  if (a.itemsize() == 4) {
    const auto values = contiguous<float>(a, name);
    std::memcpy(reinterpret_cast<float*>(points.data()), values.data(), n * sizeof(Eigen::Vector3f));
  } else {
    const auto values = contiguous<double>(a, name);
    const double* v = values.data();
    for (std::size_t i = 0; i < n; ++i) points[i] = Eigen::Vector3d(v[3 * i], v[3 * i + 1], v[3 * i + 2]).cast<float>();
  }
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "points are packed xyz");
  for (std::size_t i = 0; i < n; ++i) {
    if (!points[i].allFinite()) {
      refuse(name, "row " + std::to_string(i) + " is not finite (NaN or infinite, or beyond float32's range); drop "
                   "such rows first, e.g. points[numpy.isfinite(points).all(axis=1)]");
    }
  }
  return points;
}

std::vector<Eigen::Vector3f> normals_from(const py::handle& object, const std::string& name, std::size_t count) {
  std::vector<Eigen::Vector3f> normals = points_from(object, name, true);
  if (normals.size() != count) {
    refuse(name, "must have one normal per point: " + std::to_string(normals.size()) + " normals for " +
                     std::to_string(count) + " points");
  }
  for (std::size_t i = 0; i < normals.size(); ++i) {
    const float length = normals[i].norm();
    if (std::abs(length - 1.0f) > 1e-3f) {
      refuse(name, "row " + std::to_string(i) + " is not of unit length (|n| = " + std::to_string(length) + ")");
    }
  }
  return normals;
}

Eigen::Isometry3d pose_from(const py::handle& object, const std::string& name) {
  const std::string expected = "a 4x4 rigid transform";
  const py::array a = as_array(object, name, expected);
  if (a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4) {
    refuse(name, "must be " + expected + ", got shape " + shape_text(a));
  }
  const auto values = as_doubles(a, name, expected);
  Eigen::Matrix4d M;
  for (int k = 0; k < 16; ++k) M(k / 4, k % 4) = values.data()[k];
  if (!M.allFinite()) refuse(name, "is not finite");
  return to_pose_checked(M, name);
}

Eigen::Vector3d vector3_from(const py::handle& object, const std::string& name) {
  const std::string expected = "3 numbers";
  const py::array a = as_array(object, name, expected);
  if (a.size() != 3 || a.ndim() != 1) refuse(name, "must be " + expected + ", got shape " + shape_text(a));
  const auto values = as_doubles(a, name, expected);
  const Eigen::Vector3d v(values.data()[0], values.data()[1], values.data()[2]);
  if (!v.allFinite()) refuse(name, "is not finite");
  return v;
}

Image<std::uint16_t> image16_from(const py::handle& object, const std::string& name) {
  const std::string expected = "a uint16 array of shape (height, width)";
  const py::array a = as_array(object, name, expected);
  if (a.ndim() != 2) refuse(name, "must be " + expected + ", got shape " + shape_text(a));
  if (!py::isinstance<py::array_t<std::uint16_t>>(a)) {
    refuse(name, "must be " + expected + " in raw sensor units, got dtype " + dtype_text(a) +
                     " (depth in metres: (depth_m / calibration.depth_scale_m).round().astype(numpy.uint16), "
                     "invalid pixels 0)");
  }
  if (a.shape(0) == 0 || a.shape(1) == 0) refuse(name, "is empty");
  const auto pixels = contiguous<std::uint16_t>(a, name);
  Image<std::uint16_t> image(static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)));
  std::memcpy(image.pixels.data(), pixels.data(), image.pixels.size() * sizeof(std::uint16_t));
  return image;
}

Image<Rgb8> color_from(const py::handle& object, const std::string& name) {
  const std::string expected = "a uint8 array of shape (height, width, 3)";
  const py::array a = as_array(object, name, expected);
  if (a.ndim() != 3 || a.shape(2) != 3) refuse(name, "must be " + expected + ", got shape " + shape_text(a));
  if (!py::isinstance<py::array_t<std::uint8_t>>(a)) refuse(name, "must be " + expected + ", got dtype " + dtype_text(a));
  const auto pixels = contiguous<std::uint8_t>(a, name);
  Image<Rgb8> image(static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)));
  static_assert(sizeof(Rgb8) == 3, "colour pixels are packed");
  std::memcpy(reinterpret_cast<std::uint8_t*>(image.pixels.data()), pixels.data(), image.pixels.size() * sizeof(Rgb8));
  return image;
}

py::array_t<double> to_numpy(const Eigen::Isometry3d& T) { return to_numpy(Eigen::MatrixXd(T.matrix())); }

py::array_t<double> to_numpy(const Eigen::MatrixXd& M) {
  py::array_t<double> a({M.rows(), M.cols()});
  auto out = a.mutable_unchecked<2>();
  for (Eigen::Index r = 0; r < M.rows(); ++r) {
    for (Eigen::Index c = 0; c < M.cols(); ++c) out(r, c) = M(r, c);
  }
  return a;
}

py::array_t<double> to_numpy(const Eigen::Vector3d& v) {
  py::array_t<double> a(3);
  for (int i = 0; i < 3; ++i) a.mutable_data()[i] = v[i];
  return a;
}

py::array_t<float> adopt_points(std::vector<Eigen::Vector3f>&& points) {
  const auto n = static_cast<py::ssize_t>(points.size());
  return adopt<float>(std::move(points), {n, 3});
}

}  // namespace recal::python
