#include "recal/pipeline/reference_model_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>

#include "model_bytes.hpp"
#include "recal/core/error.hpp"
#include "recal/features/keypoint_registration.hpp"
#include "recal/io/atomic_file.hpp"
#include "recal/io/calibration_io.hpp"

namespace recal {

namespace {

using detail::ByteReader;
using detail::ByteWriter;

// File layout (docs/FORMATS.md): signature, version, byte-order mark; the key with its checksum; the body with its
// checksum. Values are written in this machine's byte order, and the mark refuses a file of the other order.
constexpr char kSignature[8] = {'r', 'e', 'c', 'a', 'l', 'R', 'M', '\n'};
constexpr std::uint32_t kByteOrderMark = 0x01020304;

// Eigen's fixed-size vectors and matrices are their scalars, packed (no padding for these sizes).
static_assert(sizeof(Eigen::Vector3f) == 12 && sizeof(Eigen::Matrix3f) == 36 && sizeof(Eigen::Vector3d) == 24);

// Arrays of plain values (numbers, Eigen's fixed-size vectors, enums of one byte) as their bytes.
template <typename T>
void write_packed(ByteWriter& w, const std::vector<T>& v) {
  w.section(v.data(), v.size() * sizeof(T));
}

template <typename T>
std::vector<T> read_packed(ByteReader& r) {
  const std::uint64_t bytes = r.section_size();
  if (bytes % sizeof(T) != 0) r.fail("an array's size is no multiple of its element");
  std::vector<T> v(static_cast<std::size_t>(bytes / sizeof(T)));
  r.read(static_cast<void*>(v.data()), static_cast<std::size_t>(bytes));
  return v;
}

void write_cloud(ByteWriter& w, const PointCloud& c) {
  write_packed(w, c.points);
  write_packed(w, c.normals);
  write_packed(w, c.covariances);
  write_packed(w, c.intensities);
  write_packed(w, c.colors);
  write_packed(w, c.valid);
  w.value<std::uint64_t>(c.width);
  w.value<std::uint64_t>(c.height);
}

PointCloud read_cloud(ByteReader& r) {
  PointCloud c;
  c.points = read_packed<Eigen::Vector3f>(r);
  c.normals = read_packed<Eigen::Vector3f>(r);
  c.covariances = read_packed<Eigen::Matrix3f>(r);
  c.intensities = read_packed<float>(r);
  c.colors = read_packed<Rgb8>(r);
  c.valid = read_packed<std::uint8_t>(r);
  c.width = r.value<std::uint64_t>();
  c.height = r.value<std::uint64_t>();
  return c;
}

void write_patches(ByteWriter& w, const ReferencePatches& p) {
  w.value<std::int32_t>(p.patch_px);
  w.value<std::int32_t>(p.patches_x);
  w.value<std::int32_t>(p.patches_y);
  w.value<std::int32_t>(p.width);
  w.value<double>(p.normal_noise_scale);
  w.value<std::uint64_t>(p.planes.size());
  for (const PatchPlane& plane : p.planes) {
    w.value<std::uint8_t>(plane.planar);
    w.raw(plane.centroid.data(), sizeof(double) * 3);
    w.raw(plane.normal.data(), sizeof(double) * 3);
    w.raw(plane.normal_covariance.data(), sizeof(double) * 9);
    w.value<double>(plane.difference_variance_m2);
  }
  write_packed(w, p.plane_of_pixel);
}

ReferencePatches read_patches(ByteReader& r) {
  ReferencePatches p;
  p.patch_px = r.value<std::int32_t>();
  p.patches_x = r.value<std::int32_t>();
  p.patches_y = r.value<std::int32_t>();
  p.width = r.value<std::int32_t>();
  p.normal_noise_scale = r.value<double>();
  constexpr std::size_t kPlaneBytes = 1 + sizeof(double) * (3 + 3 + 9 + 1);
  p.planes.resize(static_cast<std::size_t>(r.count(kPlaneBytes)));
  for (PatchPlane& plane : p.planes) {
    plane.planar = r.value<std::uint8_t>() != 0;
    for (int i = 0; i < 3; ++i) plane.centroid[i] = r.value<double>();
    for (int i = 0; i < 3; ++i) plane.normal[i] = r.value<double>();
    for (int i = 0; i < 9; ++i) plane.normal_covariance.data()[i] = r.value<double>();
    plane.difference_variance_m2 = r.value<double>();
  }
  p.plane_of_pixel = read_packed<std::int32_t>(r);
  return p;
}

void write_mat(ByteWriter& w, const cv::Mat& m) {
  const cv::Mat packed = m.isContinuous() ? m : m.clone();
  w.value<std::int32_t>(packed.rows);
  w.value<std::int32_t>(packed.cols);
  w.value<std::int32_t>(packed.type());
  w.section(packed.data, packed.total() * packed.elemSize());
}

cv::Mat read_mat(ByteReader& r) {
  const int rows = r.value<std::int32_t>(), cols = r.value<std::int32_t>(), type = r.value<std::int32_t>();
  const std::uint64_t bytes = r.section_size();
  if (rows < 0 || cols < 0 || type < 0 || type >= CV_DEPTH_MAX * CV_CN_MAX) r.fail("an image has a bad shape");
  // Checked before the image is allocated (the body's checksum is checked after it is decoded), without overflow:
  // rows x cols < 2^62, and no more pixels than the bytes hold.
  const auto element = static_cast<std::uint64_t>(CV_ELEM_SIZE(type));
  const std::uint64_t pixels = static_cast<std::uint64_t>(rows) * static_cast<std::uint64_t>(cols);
  if (element == 0 || pixels > bytes / element || pixels * element != bytes) {
    r.fail("an image's size disagrees with its shape");
  }
  cv::Mat m(rows, cols, type);
  r.read(m.data, static_cast<std::size_t>(bytes));
  return m;
}

// cv::KeyPoint field by field: its layout is OpenCV's, not the file's.
void write_keypoints(ByteWriter& w, const std::vector<cv::KeyPoint>& keypoints) {
  w.value<std::uint64_t>(keypoints.size());
  for (const cv::KeyPoint& k : keypoints) {
    for (float f : {k.pt.x, k.pt.y, k.size, k.angle, k.response}) w.value<float>(f);
    w.value<std::int32_t>(k.octave);
    w.value<std::int32_t>(k.class_id);
  }
}

std::vector<cv::KeyPoint> read_keypoints(ByteReader& r) {
  std::vector<cv::KeyPoint> keypoints(static_cast<std::size_t>(r.count(5 * sizeof(float) + 2 * sizeof(std::int32_t))));
  for (cv::KeyPoint& k : keypoints) {
    k.pt.x = r.value<float>();
    k.pt.y = r.value<float>();
    k.size = r.value<float>();
    k.angle = r.value<float>();
    k.response = r.value<float>();
    k.octave = r.value<std::int32_t>();
    k.class_id = r.value<std::int32_t>();
  }
  return keypoints;
}

void write_timings(ByteWriter& w, const FeatureTimings& t) {
  for (double ms : {t.tone_map_ms, t.detect_ms, t.describe_ms}) w.value<double>(ms);
}

FeatureTimings read_timings(ByteReader& r) {
  FeatureTimings t;
  t.tone_map_ms = r.value<double>();
  t.detect_ms = r.value<double>();
  t.describe_ms = r.value<double>();
  return t;
}

// Everything of a KeypointFrame but its calibration and lifter, which the model's calibration gives back.
void write_keypoint_frame(ByteWriter& w, const KeypointFrame& f) {
  write_mat(w, f.image8);
  write_keypoints(w, f.features.keypoints);
  write_mat(w, f.features.descriptors);
  w.value<std::int32_t>(static_cast<std::int32_t>(f.features.kind));
  write_timings(w, f.features.timings);
  write_packed(w, f.points);
  w.value<std::int32_t>(f.detected);
  w.value<float>(f.detection_hint.weakest_kept_response);
  write_packed(w, f.lift_report.points);
  write_packed(w, f.lift_report.source_index);
  write_packed(w, f.lift_report.status);
  for (int n : {f.lift_report.too_few_depths, f.lift_report.discontinuities, f.lift_report.outside}) {
    w.value<std::int32_t>(n);
  }
  w.value<double>(f.lift_report.time_ms);
  write_keypoints(w, f.unlifted);
  write_timings(w, f.timings);
  w.value<double>(f.lift_ms);
}

KeypointFrame read_keypoint_frame(ByteReader& r, const Calibration& calibration,
                                  const std::shared_ptr<const KeypointLifter>& lifter) {
  KeypointFrame f;
  f.calibration = calibration;
  f.lifter = lifter;
  f.image8 = read_mat(r);
  f.features.keypoints = read_keypoints(r);
  f.features.descriptors = read_mat(r);
  const int kind = r.value<std::int32_t>();
  if (kind < 0 || kind > static_cast<int>(DescriptorKind::kFloat)) r.fail("unknown descriptor kind");
  f.features.kind = static_cast<DescriptorKind>(kind);
  f.features.timings = read_timings(r);
  f.points = read_packed<Eigen::Vector3d>(r);
  f.detected = r.value<std::int32_t>();
  f.detection_hint.weakest_kept_response = r.value<float>();
  f.lift_report.points = read_packed<Eigen::Vector3d>(r);
  f.lift_report.source_index = read_packed<int>(r);
  f.lift_report.status = read_packed<LiftStatus>(r);
  f.lift_report.too_few_depths = r.value<std::int32_t>();
  f.lift_report.discontinuities = r.value<std::int32_t>();
  f.lift_report.outside = r.value<std::int32_t>();
  f.lift_report.time_ms = r.value<double>();
  f.unlifted = read_keypoints(r);
  f.timings = read_timings(r);
  f.lift_ms = r.value<double>();
  if (f.points.size() != f.features.keypoints.size()) r.fail("keypoints and their 3D points disagree in number");
  return f;
}

// The file opened for reading, closed when the last holder lets go.
std::shared_ptr<const int> open_file(const std::filesystem::path& file, std::uint64_t& size) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(file.string(), std::string("cannot open the saved reference model: ") + std::strerror(errno));
  auto owned = std::shared_ptr<const int>(new int(fd), [](const int* f) {
    ::close(*f);
    delete f;
  });
  struct stat st {};
  if (::fstat(fd, &st) != 0 || st.st_size < 0) {
    throw Error(file.string(), std::string("cannot read the saved reference model: ") + std::strerror(errno));
  }
  size = static_cast<std::uint64_t>(st.st_size);
  return owned;
}

void write_key(ByteWriter& w, const ReferenceModelKey& key) {
  w.value<std::uint64_t>(key.frames);
  w.value<std::uint64_t>(key.calibration);
  w.value<std::uint64_t>(key.options);
  w.text(key.first_frame_checksum);
}


}  // namespace

namespace detail {

// The one place that reads and writes a ReferenceModel's private state.
struct ReferenceModelAccess {
  static void write_body(ByteWriter& w, const ReferenceModel& m) {
    w.value<std::int32_t>(m.depth_.width);
    w.value<std::int32_t>(m.depth_.height);
    write_packed(w, m.depth_.pixels);
    write_packed(w, m.backprojector_->rays().x());
    write_packed(w, m.backprojector_->rays().y());
    write_cloud(w, m.cloud_);
    write_packed(w, m.workspace_mask_);  // the workspace cloud is the cloud masked by it
    w.value<std::uint64_t>(m.workspace_pixels_);
    w.value<double>(m.median_depth_m_);
    w.value<double>(m.measured_noise_scale_);
    write_patches(w, m.patches_);
    write_patches(w, m.workspace_patches_);
    w.value<std::uint64_t>(m.keypoint_detectors_.size());
    for (const ReferenceKeypoints& k : m.keypoint_detectors_) {
      w.text(k.registration->options().features.spec());
      write_keypoint_frame(w, *k.whole_frame);
      const bool separate = k.workspace != k.whole_frame;
      w.value<std::uint8_t>(separate);
      if (separate) write_keypoint_frame(w, *k.workspace);
    }
  }

  static std::shared_ptr<const ReferenceModel> model(ByteReader& r, const Calibration& calibration,
                                                     const ReferenceOptions& options) {
    std::shared_ptr<ReferenceModel> m(new ReferenceModel());
    m->calibration_ = calibration;
    m->patch_options_ = options.patches;
    m->depth_.width = r.value<std::int32_t>();
    m->depth_.height = r.value<std::int32_t>();
    m->depth_.pixels = read_packed<std::uint16_t>(r);
    if (m->depth_.width != calibration.camera.width || m->depth_.height != calibration.camera.height ||
        m->depth_.pixels.size() != m->depth_.size()) {
      r.fail("its depth image is not of the calibration's size");
    }
    std::vector<float> ray_x = read_packed<float>(r);
    std::vector<float> ray_y = read_packed<float>(r);
    if (ray_x.size() != m->depth_.size() || ray_y.size() != m->depth_.size()) {
      r.fail("its ray table is not of the depth image's size");
    }
    const RayTable rays(calibration.camera, std::move(ray_x), std::move(ray_y));
    m->backprojector_ = std::make_shared<const Backprojector>(m->calibration_, rays);
    m->cloud_ = read_cloud(r);
    m->workspace_mask_ = read_packed<std::uint8_t>(r);
    if (m->workspace_mask_.size() != m->depth_.size()) r.fail("its workspace mask is not of the depth image's size");
    m->workspace_pixels_ = r.value<std::uint64_t>();
    m->median_depth_m_ = r.value<double>();
    m->measured_noise_scale_ = r.value<double>();
    m->patches_ = read_patches(r);
    m->workspace_patches_ = read_patches(r);
    const PointCloud& c = m->cloud_;
    if (c.size() != m->depth_.size() || c.valid.size() != c.size() || c.normals.size() != c.size()) {
      r.fail("the reference cloud is not of the depth image's size");
    }
    read_detectors(r, *m, options, rays);
    if (!r.at_end()) r.fail("bytes follow the model");
    return m;
  }

 private:
  static void read_detectors(ByteReader& r, ReferenceModel& m, const ReferenceOptions& options,
                             const RayTable& rays) {
    const std::vector<KeypointRegistrationOptions> wanted = coarse_keypoint_options(options, m.calibration_);
    const std::uint64_t count = r.value<std::uint64_t>();
    if (count != 0 && count != wanted.size()) r.fail("it holds another number of keypoint detectors");
    for (std::size_t i = 0; i < count; ++i) {
      ReferenceKeypoints k;
      k.registration = std::make_shared<const KeypointRegistration>(wanted[i]);
      if (r.text() != wanted[i].features.spec()) r.fail("its keypoint detectors are not the options' ones");
      const auto lifter = std::make_shared<const KeypointLifter>(m.calibration_, wanted[i].lifting, rays);
      k.whole_frame = std::make_shared<const KeypointFrame>(read_keypoint_frame(r, m.calibration_, lifter));
      k.workspace = r.value<std::uint8_t>()
                        ? std::make_shared<const KeypointFrame>(read_keypoint_frame(r, m.calibration_, lifter))
                        : k.whole_frame;
      m.keypoint_detectors_.push_back(std::move(k));
    }
  }
};

}  // namespace detail

std::uint64_t calibration_checksum(const Calibration& calibration) {
  return detail::checksum64(calibration_to_json(calibration).dump());
}

std::uint64_t model_options_checksum(const ReferenceOptions& options, const Calibration& calibration) {
  ByteWriter w;
  w.value<std::uint32_t>(kReferenceModelFileVersion);
  w.value<std::uint8_t>(options.prepare_keypoints);
  for (KeypointRegistrationOptions k : coarse_keypoint_options(options, calibration)) {
    k.features.num_threads = 1;  // in spec() when not 1; results do not depend on it
    w.text(k.features.spec());
    w.value<std::int32_t>(static_cast<std::int32_t>(k.image));
    w.value<std::int32_t>(k.lifting.min_valid);
    w.value<double>(k.lifting.max_spread_m);
    w.value<std::uint8_t>(k.lifting.subpixel_rays);
  }
  const NormalOptions& n = options.normals;
  w.value<std::int32_t>(n.k);
  w.value<float>(n.max_radius_m);
  w.value<std::int32_t>(n.window_radius_px);
  w.value<float>(n.max_depth_jump_m);
  w.value<std::int32_t>(n.min_neighbors);
  w.value<std::int32_t>(static_cast<std::int32_t>(n.orientation));
  const PatchOptions& p = options.patches;
  w.value<std::int32_t>(p.patch_px);
  for (double v : {p.min_valid_fraction, p.min_front_fraction, p.max_plane_rms_sigmas, p.min_plane_rms_floor_m,
                   p.min_consistent_fraction, p.agreement_sigmas}) {
    w.value<double>(v);
  }
  w.value<std::uint64_t>(p.min_samples);
  w.value<double>(options.workspace_margin_m);
  return detail::checksum64(w.bytes());
}

std::filesystem::path saved_model_path(const std::filesystem::path& calibration_file) {
  std::filesystem::path file = calibration_file;
  if (file.extension() == ".refmodel") return file += ".refmodel";
  return file.replace_extension(".refmodel");
}

void save_reference_model(const std::filesystem::path& file, const ReferenceModel& model,
                          const ReferenceModelKey& key) {
  // Not durable (no fsync): a model lost to a power failure is built again; a torn one cannot be seen.
  AtomicFileWriter out(file, /*durable=*/false);
  ByteWriter head(out);
  head.raw(kSignature, sizeof kSignature);
  head.value<std::uint32_t>(kReferenceModelFileVersion);
  head.value<std::uint32_t>(kByteOrderMark);
  ByteWriter key_bytes;
  write_key(key_bytes, key);
  head.text(key_bytes.bytes());
  head.value<std::uint64_t>(detail::checksum64(key_bytes.bytes()));
  head.flush();
  // The body streams to the file as it is written, its checksum last: a save never holds the file in memory.
  ByteWriter body(out);
  detail::ReferenceModelAccess::write_body(body, model);
  body.value<std::uint64_t>(body.checksum());
  body.flush();
  out.commit();
}

SavedReferenceModel::SavedReferenceModel(const std::filesystem::path& file)
    : file_(file), fd_(open_file(file, size_)) {
  ByteReader r(*fd_, 0, size_, file.string());
  char signature[sizeof kSignature];
  for (char& c : signature) c = r.value<char>();
  if (!std::equal(std::begin(signature), std::end(signature), std::begin(kSignature))) {
    throw Error(file.string(), "not a saved reference model (its signature is wrong)");
  }
  version_ = r.value<std::uint32_t>();
  if (r.value<std::uint32_t>() != kByteOrderMark) {
    throw Error(file.string(), "a saved reference model of another byte order");
  }
  if (version_ != kReferenceModelFileVersion) {
    throw Error(file.string(), "a saved reference model of format version " + std::to_string(version_) +
                                   ", this recal reads version " + std::to_string(kReferenceModelFileVersion));
  }
  const std::string key_bytes = r.text();
  if (r.value<std::uint64_t>() != detail::checksum64(key_bytes)) r.fail("its key's checksum does not match");
  ByteReader k(key_bytes, file.string());
  key_.frames = k.value<std::uint64_t>();
  key_.calibration = k.value<std::uint64_t>();
  key_.options = k.value<std::uint64_t>();
  key_.first_frame_checksum = k.text();
  body_offset_ = size_ - r.remaining();
  if (r.remaining() < sizeof(std::uint64_t)) r.fail("it ends early");
}

std::shared_ptr<const ReferenceModel> SavedReferenceModel::model(const Calibration& calibration,
                                                                 const ReferenceOptions& options) const {
  // Decoded straight from the file into the model's arrays; nothing of it is used unless the checksum holds.
  const std::uint64_t body_end = size_ - sizeof(std::uint64_t);
  ByteReader body(*fd_, body_offset_, body_end, file_.string());
  auto model = detail::ReferenceModelAccess::model(body, calibration, options);
  ByteReader trailer(*fd_, body_end, size_, file_.string());
  if (trailer.value<std::uint64_t>() != body.checksum()) body.fail("its checksum does not match");
  return model;
}

}  // namespace recal
