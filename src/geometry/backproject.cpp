#include "recal/geometry/backproject.hpp"

#include <limits>
#include <string>

#include "recal/core/error.hpp"

namespace recal {

namespace {

constexpr std::size_t kDepthCodes = 65536;

std::string size_text(int width, int height) { return std::to_string(width) + "x" + std::to_string(height); }

template <typename Pixel>
void check_size(const Image<Pixel>& image, const Intrinsics& camera, const char* what) {
  if (!image.same_size(camera.width, camera.height) || image.size() != static_cast<std::size_t>(camera.width) *
                                                                           static_cast<std::size_t>(camera.height)) {
    throw Error(std::string("backproject: the ") + what + " image is " + size_text(image.width, image.height) +
                " but the calibration's camera is " + size_text(camera.width, camera.height));
  }
}

// Resizes the organized cloud to the camera's grid (a no-op when it already has it) and drops attributes this
// frame does not provide. clear() keeps capacity, so a per-frame call allocates nothing.
void prepare_output(const Intrinsics& camera, bool with_intensities, PointCloud& out) {
  const std::size_t n = static_cast<std::size_t>(camera.width) * static_cast<std::size_t>(camera.height);
  out.width = static_cast<std::size_t>(camera.width);
  out.height = static_cast<std::size_t>(camera.height);
  out.points.resize(n);
  out.valid.resize(n);
  out.normals.clear();
  out.covariances.clear();
  out.colors.clear();
  if (with_intensities) {
    out.intensities.resize(n);
  } else {
    out.intensities.clear();
  }
}

// The per-pixel loop shared by both frames: z from the lookup table, `map` writes the point from z and the ray.
// It runs over raw arrays and touches each once, in order, because it is memory-bound.
template <class Map>
void backproject_pixels(const Intrinsics& camera, const std::vector<float>& depth_m, const RayTable& rays,
                        const DepthImage& depth, const IrImage* ir, PointCloud& out, Map map) {
  check_size(depth, camera, "depth");
  if (ir) check_size(*ir, camera, "IR");
  prepare_output(camera, ir != nullptr, out);
  const std::size_t n = depth.size();
  const std::uint16_t* raw = depth.pixels.data();
  const float* lut = depth_m.data();
  const float* rx = rays.x().data();
  const float* ry = rays.y().data();
  float* xyz = out.points.data()->data();  // Eigen::Vector3f is three packed floats
  std::uint8_t* valid = out.valid.data();
  for (std::size_t i = 0; i < n; ++i) {
    const float z = lut[raw[i]];  // NaN for invalid codes: it propagates into x and y without a branch
    map(z, rx[i], ry[i], xyz + 3 * i);
    valid[i] = static_cast<std::uint8_t>(z == z);  // false only for NaN
  }
  if (ir) {
    const std::uint16_t* src = ir->pixels.data();
    float* dst = out.intensities.data();
    for (std::size_t i = 0; i < n; ++i) dst[i] = static_cast<float>(src[i]);
  }
}

void attach_colors(const Frame& frame, const Intrinsics& camera, PointCloud& out) {
  if (!frame.color) return;
  check_size(*frame.color, camera, "colour");
  out.colors = frame.color->pixels;
}

}  // namespace

Backprojector::Backprojector(const Calibration& calibration) : Backprojector(calibration, RayTable()) {}

Backprojector::Backprojector(const Calibration& calibration, RayTable rays)
    : calibration_(calibration), rays_(std::move(rays)) {
  calibration.validate("backprojector");
  if (rays_.x().empty()) {
    rays_ = RayTable(calibration.camera);
  } else if (rays_.intrinsics() != calibration.camera) {
    throw Error("backprojector: the ray table given is of another camera", ErrorKind::kUsage);
  }
  // One entry per possible raw code: the per-pixel work becomes a table lookup, and NaN propagates through the
  // ray multiplication, so invalid pixels need no branch.
  depth_m_.resize(kDepthCodes);
  for (std::size_t raw = 0; raw < kDepthCodes; ++raw) {
    const auto code = static_cast<std::uint16_t>(raw);
    depth_m_[raw] = calibration.is_valid_depth(code) ? static_cast<float>(raw * calibration.depth_scale_m)
                                                     : std::numeric_limits<float>::quiet_NaN();
  }
}

void Backprojector::backproject(const DepthImage& depth, PointCloud& out, const IrImage* ir) const {
  // p = z (x/z, y/z, 1)
  backproject_pixels(calibration_.camera, depth_m_, rays_, depth, ir, out,
                     [](float z, float a, float b, float* p) {
                       p[0] = a * z;
                       p[1] = b * z;
                       p[2] = z;
                     });
}

void Backprojector::backproject(const DepthImage& depth, const Eigen::Isometry3d& T_target_camera, PointCloud& out,
                                const IrImage* ir) const {
  // p_target = R (z ray) + t = z (R ray) + t, with R ray affine in the two ray coordinates.
  const Eigen::Matrix3f R = T_target_camera.linear().cast<float>();
  const Eigen::Vector3f t = T_target_camera.translation().cast<float>();
  backproject_pixels(calibration_.camera, depth_m_, rays_, depth, ir, out,
                     [&R, &t](float z, float a, float b, float* p) {
                       p[0] = z * (R(0, 0) * a + R(0, 1) * b + R(0, 2)) + t.x();
                       p[1] = z * (R(1, 0) * a + R(1, 1) * b + R(1, 2)) + t.y();
                       p[2] = z * (R(2, 0) * a + R(2, 1) * b + R(2, 2)) + t.z();
                     });
}

PointCloud Backprojector::backproject(const Frame& frame) const {
  PointCloud out;
  backproject(frame.depth, out, frame.ir ? &*frame.ir : nullptr);
  attach_colors(frame, calibration_.camera, out);
  return out;
}

PointCloud backproject(const Frame& frame, const Calibration& calibration, const Eigen::Isometry3d& T_target_camera) {
  const Backprojector backprojector(calibration);
  PointCloud out;
  backprojector.backproject(frame.depth, T_target_camera, out, frame.ir ? &*frame.ir : nullptr);
  attach_colors(frame, calibration.camera, out);
  return out;
}

}  // namespace recal
