// recal.Reference, recal.Recalibrator, recal.BumpMonitor and their results (pipeline/).
//
// The C++ Recalibrator and BumpMonitor keep a reference to their ReferenceModel; here the model is shared by the
// Python Reference object and every Recalibrator and BumpMonitor made from it (std::shared_ptr), so it lives as
// long as the last of them. Results carry the fields of `recal recalibrate --json` / `recal monitor --json`
// (pipeline/result_json.hpp) as a dict, with attribute access.
#include <pybind11/stl.h>

#include <memory>
#include <mutex>

#include "arrays.hpp"
#include "bindings.hpp"
#include "json.hpp"
#include "recal/core/error.hpp"
#include "recal/core/names.hpp"
#include "recal/features/feature_config.hpp"
#include "recal/io/recording.hpp"
#include "recal/pipeline/bump_monitor.hpp"
#include "recal/pipeline/calibration_lineage.hpp"
#include "recal/pipeline/calibration_store.hpp"
#include "recal/pipeline/recalibrator.hpp"
#include "recal/pipeline/reference_recording.hpp"
#include "recal/pipeline/result_json.hpp"
#include "recal/pipeline/verdict_advice.hpp"

namespace recal::python {
namespace {

using namespace pybind11::literals;

struct ReferenceObject {
  std::shared_ptr<const ReferenceModel> model;
  std::string recording;  ///< the reference recording's directory; empty when built from arrays
  bool recaptured = false;
};
using ReferenceHandle = std::shared_ptr<ReferenceObject>;

// How the reference is built (the keyword arguments shared by Reference, Recalibrator and BumpMonitor).
struct ReferenceSettings {
  std::optional<std::string> detector;
  bool keypoints = true;
  bool recaptured = false;
  int num_threads = 1;

  ReferenceOptions options() const {
    ReferenceOptions o;
    o.num_threads = num_threads;
    o.prepare_keypoints = keypoints;
    if (detector) o.keypoints.features = parse_feature_config(*detector);
    o.detector_from_calibration = !detector;
    return o;
  }
  ReferenceCapture capture() const { return recaptured ? ReferenceCapture::kRecaptured : ReferenceCapture::kRecorded; }
};

bool recommitted(const std::string& file) { return !file.empty() && !CalibrationStore(file).history().empty(); }

// One (H, W) image, or several stacked as (F, H, W).
std::vector<Image<std::uint16_t>> images_from(const py::object& object, const std::string& name) {
  const py::array a = py::array::ensure(object);
  std::vector<Image<std::uint16_t>> images;
  if (a && a.ndim() == 3) {
    if (a.shape(0) == 0) throw Error(name + " has no frames", ErrorKind::kBadInput);
    for (py::ssize_t f = 0; f < a.shape(0); ++f) {
      images.push_back(image16_from(a[py::int_(f)], name + "[" + std::to_string(f) + "]"));
    }
  } else {
    images.push_back(image16_from(object, name));
  }
  return images;
}

ReferenceHandle reference_from_arrays(const py::object& depth, const py::object& ir,
                                      const CalibrationObject& calibration, const ReferenceSettings& settings) {
  std::vector<Frame> frames;
  for (Image<std::uint16_t>& image : images_from(depth, "reference_depth")) {
    frames.emplace_back();
    frames.back().index = static_cast<int>(frames.size()) - 1;
    frames.back().depth = std::move(image);
  }
  if (!ir.is_none()) {
    std::vector<Image<std::uint16_t>> irs = images_from(ir, "reference_ir");
    if (irs.size() != frames.size()) {
      throw Error("reference_ir must hold one image per reference_depth image (" + std::to_string(irs.size()) +
                      " for " + std::to_string(frames.size()) + ")",
                  ErrorKind::kBadInput);
    }
    for (std::size_t i = 0; i < frames.size(); ++i) {
      if (!irs[i].same_size(frames[i].depth)) {
        throw Error("reference_ir must have reference_depth's shape", ErrorKind::kBadInput);
      }
      frames[i].ir = std::move(irs[i]);
    }
  }
  auto handle = std::make_shared<ReferenceObject>();
  handle->recaptured = settings.recaptured;
  const Calibration given = calibration.value;
  const std::string file = calibration.file.empty() ? "calibration" : calibration.file;
  const bool replaced = recommitted(calibration.file);
  const ReferenceOptions options = settings.options();
  py::gil_scoped_release unlocked;
  // The calibration stands for its frames as a recording's own calibration.json does (the CLI's lineage).
  const CalibrationSource source{&given, file, replaced};
  const Calibration anchored = anchored_calibration(source, std::nullopt, frame_checksum(frames.front()),
                                                    settings.capture());
  handle->model = std::make_shared<const ReferenceModel>(anchored, frames, options);
  return handle;
}

ReferenceHandle reference_from_recording(const std::string& path, const py::object& calibration, std::size_t frames,
                                         const ReferenceSettings& settings) {
  std::optional<GivenCalibration> given;
  if (!calibration.is_none()) {
    const auto& c = calibration.cast<const CalibrationObject&>();
    given = GivenCalibration{c.value, c.file.empty() ? "calibration" : c.file};
  }
  if (frames < 1) throw Error("frames must be at least 1", ErrorKind::kUsage);
  auto handle = std::make_shared<ReferenceObject>();
  handle->recording = path;
  handle->recaptured = settings.recaptured;
  const ReferenceOptions options = settings.options();
  py::gil_scoped_release unlocked;
  const RecordingReader recording(path);
  handle->model = std::shared_ptr<const ReferenceModel>(
      load_reference_model(recording, given, options, frames, settings.capture()));
  return handle;
}

Frame current_frame(const py::object& depth, const py::object& ir, int index) {
  Frame frame;
  frame.index = index;
  frame.depth = image16_from(depth, "depth");
  if (!ir.is_none()) {
    frame.ir = image16_from(ir, "ir");
    if (!frame.ir->same_size(frame.depth)) throw Error("ir must have depth's shape", ErrorKind::kBadInput);
  }
  return frame;
}

// A pipeline result as the CLI's JSON, with dict and attribute access.
struct JsonResult {
  py::dict fields;
};

void bind_json_result(py::module_& m) {
  py::class_<JsonResult>(m, "_JsonResult")
      .def("to_dict", [](const JsonResult& r) { return py::module_::import("copy").attr("deepcopy")(r.fields); },
           "The fields as the CLI's --json prints them (a new dict; numbers JSON cannot hold are None).")
      .def("keys", [](const JsonResult& r) { return r.fields.attr("keys")(); })
      .def("__getitem__", [](const JsonResult& r, const std::string& key) -> py::object {
        if (!r.fields.contains(key)) throw py::key_error(key);
        return r.fields[py::str(key)];
      })
      .def("__contains__", [](const JsonResult& r, const std::string& key) { return r.fields.contains(key); })
      .def("__getattr__", [](const JsonResult& r, const std::string& key) -> py::object {
        if (!r.fields.contains(key)) {
          throw py::attribute_error("no field '" + key + "' (the fields are those of the CLI's --json: keys())");
        }
        return r.fields[py::str(key)];
      });
}

struct RecalibrationObject : JsonResult {
  RecalibrationResult result;
  std::string frame_checksum;  ///< of the current frame, for the record an updated calibration keeps
  int frame_index = 0;
};

struct RecalibratorObject {
  ReferenceHandle reference;  // declared first: destroyed after the recalibrator that refers to its model
  std::unique_ptr<Recalibrator> recalibrator;
};

struct RecalibrationSettings {
  std::string mode = to_string(RecalibrationOptions{}.mode);
  std::string method = to_string(RecalibrationOptions{}.method);
  bool keypoints = RecalibrationOptions{}.use_keypoints;
  py::object init = py::none();
  py::object gravity = py::none();
  std::optional<double> tolerance_m;
  std::optional<double> tolerance_deg;
  int num_threads = 1;

  RecalibrationOptions options(const Calibration& calibration) const {
    RecalibrationOptions o;
    o.mode = parse_motion_mode(mode);
    o.method = parse_registration_method(method);
    o.use_keypoints = keypoints;
    o.num_threads = num_threads;
    if (!init.is_none()) o.initial_T_reference_current = pose_from(init, "init");
    if (!gravity.is_none()) {
      const Eigen::Vector3d g = vector3_from(gravity, "gravity");
      if (g.norm() == 0) throw Error("gravity must not be all zero", ErrorKind::kUsage);
      o.gravity_current = g;
    }
    if (tolerance_m || tolerance_deg) {
      PoseTolerance tolerance = calibration.tolerance.value_or(PoseTolerance{});
      if (tolerance_m) tolerance.translation_m = *tolerance_m;
      if (tolerance_deg) tolerance.rotation_deg = *tolerance_deg;
      if (!(tolerance.translation_m > 0 && tolerance.rotation_deg > 0)) {
        throw Error("tolerance_m and tolerance_deg must be positive", ErrorKind::kUsage);
      }
      o.verdict.tolerance = tolerance;
    }
    return o;
  }
};

RecalibratorObject make_recalibrator(ReferenceHandle reference, const RecalibrationSettings& settings) {
  if (settings.mode == "bench-moved" && !reference->model->calibration().workspace_world) {
    throw Error("mode 'bench-moved' needs the workspace box of the bench (the calibration's workspace_world)",
                ErrorKind::kUsage);
  }
  RecalibratorObject r;
  const RecalibrationOptions options = settings.options(reference->model->calibration());
  r.reference = std::move(reference);
  py::gil_scoped_release unlocked;
  r.recalibrator = std::make_unique<Recalibrator>(*r.reference->model, options);
  return r;
}

// The reference of a Recalibrator or BumpMonitor: a Reference given as the first argument, or one built from
// arrays and a calibration.
ReferenceHandle reference_argument(const py::object& reference_depth, const py::object& reference_ir,
                                   const py::object& calibration, const ReferenceSettings& settings,
                                   bool reference_options_given) {
  if (py::isinstance<ReferenceObject>(reference_depth)) {
    if (!reference_ir.is_none() || !calibration.is_none() || reference_options_given) {
      throw Error("with a recal.Reference, give neither reference_ir, calibration, detector nor "
                  "reference_recaptured: the reference was built with them",
                  ErrorKind::kUsage);
    }
    return reference_depth.cast<ReferenceHandle>();
  }
  if (calibration.is_none() || !py::isinstance<CalibrationObject>(calibration)) {
    throw Error("calibration must be a recal.Calibration (with reference_depth as arrays)", ErrorKind::kUsage);
  }
  return reference_from_arrays(reference_depth, reference_ir, calibration.cast<const CalibrationObject&>(), settings);
}

RecalibrationRecord record_of(const RecalibratorObject& r, const RecalibrationObject& result,
                              const std::string& current_recording) {
  if (!result.result.accepted) {
    throw Error("the recalibration was rejected (" + to_string(result.result.reason) +
                    "): there is no new calibration to write",
                ErrorKind::kUsage);
  }
  RecalibrationRecord record;
  record.reference_recording = r.reference->recording;
  record.current_recording = current_recording;
  record.current_frame = result.frame_index;
  record.current_frame_checksum = result.frame_checksum;
  record.reference_recaptured = r.reference->recaptured;
  return record;
}

struct MonitorObject {
  ReferenceHandle reference;  // declared first: destroyed after the monitor that refers to its model
  std::unique_ptr<BumpMonitor> monitor;
  std::mutex mutex;           // observe() changes the monitor's state; Python threads may share the object
  int next_index = 0;
};

struct ObservationObject : JsonResult {
  MonitorObservation observation;
};

const char* kReferenceKeywords =
    "detector: the IR keypoint detector of the coarse stage (e.g. 'orb'; None: the calibration's keypoint_detector, "
    "else FAST + BRIEF, then ORB). reference_recaptured: state that the reference frames were captured at the "
    "calibration's T_world_camera (the anchor moves to them).";

}  // namespace

void bind_pipeline(py::module_& m) {
  bind_json_result(m);

  py::class_<ReferenceObject, ReferenceHandle>(
      m, "Reference",
      "What recal keeps of the cell at calibration time (per-pixel median depth of the reference frames, its cloud "
      "with normals, the workspace, IR keypoints), built once and shared by Recalibrators and BumpMonitors. Its "
      "calibration is anchored at the pose the reference frames were captured at (calibration lineage).")
      .def(py::init([](const py::object& depth, const py::object& ir, const CalibrationObject& calibration,
                       const std::optional<std::string>& detector, bool keypoints, bool reference_recaptured,
                       int num_threads) {
             return reference_from_arrays(depth, ir, calibration,
                                          {detector, keypoints, reference_recaptured, num_threads});
           }),
           "depth"_a, "ir"_a, "calibration"_a, py::kw_only(), "detector"_a = py::none(), "keypoints"_a = true,
           "reference_recaptured"_a = false, "num_threads"_a = 1,
           (std::string("depth: (H, W) uint16 raw depth, or (F, H, W) for several frames (their per-pixel median "
                        "drops people who walked through); ir: the same shape or None. keypoints: prepare IR "
                        "keypoints for the coarse stage. ") +
            kReferenceKeywords)
               .c_str())
      .def_static(
          "from_recording",
          [](const std::string& path, const py::object& calibration, std::size_t frames,
             const std::optional<std::string>& detector, bool keypoints, bool reference_recaptured, int num_threads) {
            return reference_from_recording(path, calibration, frames,
                                            {detector, keypoints, reference_recaptured, num_threads});
          },
          "path"_a, "calibration"_a = py::none(), py::kw_only(), "frames"_a = kDefaultReferenceFrames,
          "detector"_a = py::none(),
          "keypoints"_a = true, "reference_recaptured"_a = false, "num_threads"_a = 1,
          (std::string("The reference of a recording, as `recal recalibrate --reference PATH` builds it: its first "
                       "`frames` frames, `calibration` instead of its calibration.json when given (both must agree "
                       "on the capture pose). ") +
           kReferenceKeywords)
              .c_str())
      .def_property_readonly(
          "calibration",
          [](const ReferenceObject& r) { return CalibrationObject{r.model->calibration(), ""}; },
          "The anchored calibration: T_world_camera is the pose the reference frames were captured at.")
      .def_property_readonly("recording", [](const ReferenceObject& r) { return r.recording; },
                             "The reference recording's path ('' when built from arrays).")
      .def_property_readonly(
          "depth",
          [](const ReferenceObject& r) {
            const DepthImage& d = r.model->depth();
            std::vector<std::uint16_t> pixels = d.pixels;
            return adopt<std::uint16_t>(std::move(pixels), {d.height, d.width});
          },
          "The reference depth (per-pixel median of the frames), (H, W) uint16.")
      .def_property_readonly("median_depth_m", [](const ReferenceObject& r) { return r.model->median_depth_m(); })
      .def_property_readonly("has_keypoints", [](const ReferenceObject& r) { return r.model->has_keypoints(); })
      .def_property_readonly("workspace_pixels", [](const ReferenceObject& r) { return r.model->workspace_pixels(); })
      .def("__repr__", [](const ReferenceObject& r) {
        return "recal.Reference(" + (r.recording.empty() ? std::string("arrays") : "'" + r.recording + "'") + ", " +
               std::to_string(r.model->calibration().camera.width) + "x" +
               std::to_string(r.model->calibration().camera.height) + (r.model->has_keypoints() ? ", keypoints" : "") +
               ")";
      });

  py::class_<RecalibrationObject, JsonResult>(
      m, "RecalibrationResult",
      "The verdict and the new extrinsic: the fields of `recal recalibrate --json` (status, reason, explanation, "
      "next_step, mode, T_reference_current, T_world_camera, confidence, coarse, fine, timings_ms, ...) as "
      "attributes and keys (to_dict()). T_* are 4x4 arrays here; `registration` is the dense stage as a "
      "RegistrationResult.")
      .def_property_readonly("accepted", [](const RecalibrationObject& r) { return r.result.accepted; })
      .def_property_readonly("T_world_camera", [](const RecalibrationObject& r) { return to_numpy(r.result.T_world_camera); },
                             "The new camera pose in the world frame (4x4).")
      .def_property_readonly(
          "T_reference_current", [](const RecalibrationObject& r) { return to_numpy(r.result.T_reference_current); },
          "The camera's motion: maps current camera coordinates into the reference camera (4x4).")
      .def_property_readonly("registration", [](const RecalibrationObject& r) { return r.result.fine; },
                             "The dense registration stage as it ended.")
      .def("__repr__", [](const RecalibrationObject& r) {
        return std::string("recal.RecalibrationResult(") +
               (r.result.accepted ? "accepted" : "rejected: " + to_string(r.result.reason)) + ", " +
               r.result.explanation + ")";
      });

  py::class_<RecalibratorObject>(
      m, "Recalibrator",
      "The main job: the new extrinsic of a bumped camera (or a moved bench) from a current frame, with a verdict. "
      "recalibrate() is reentrant: Python threads may share one Recalibrator.")
      .def(py::init([](const py::object& reference_depth, const py::object& reference_ir,
                       const py::object& calibration, const std::string& mode, const std::string& method,
                       bool keypoints, const py::object& init, const py::object& gravity,
                       std::optional<double> tolerance_m, std::optional<double> tolerance_deg,
                       const std::optional<std::string>& detector, bool reference_recaptured, int num_threads) {
             const ReferenceSettings reference{detector, keypoints && init.is_none(), reference_recaptured,
                                               num_threads};
             ReferenceHandle handle = reference_argument(reference_depth, reference_ir, calibration, reference,
                                                         detector.has_value() || reference_recaptured);
             return make_recalibrator(std::move(handle), {mode, method, keypoints, init, gravity, tolerance_m,
                                                          tolerance_deg, num_threads});
           }),
           "reference_depth"_a, "reference_ir"_a = py::none(), "calibration"_a = py::none(), py::kw_only(),
           "mode"_a = to_string(RecalibrationOptions{}.mode), "method"_a = to_string(RecalibrationOptions{}.method),
           "keypoints"_a = true, "init"_a = py::none(),
           "gravity"_a = py::none(), "tolerance_m"_a = py::none(), "tolerance_deg"_a = py::none(),
           "detector"_a = py::none(), "reference_recaptured"_a = false, "num_threads"_a = 1,
           (std::string(
                "reference_depth, reference_ir, calibration: the reference frames (as for recal.Reference) and the "
                "calibration to correct; or reference_depth = a recal.Reference alone.\n"
                "mode: one of " + join_names(motion_mode_names()) +
                " (bench-moved: only the workspace drives the registration). method: the dense stage's, one of " +
                join_names(registration_method_names()) + ". keypoints: run the IR "
                "keypoint stage. init: a guess of T_reference_current (4x4; skips keypoints). gravity: the "
                "accelerometer's reading in the current camera frame (roll and pitch of the guess). tolerance_m, "
                "tolerance_deg: the accuracy the cell needs (default: the calibration's tolerance, else 1 mm and "
                "0.05 deg). ") +
            kReferenceKeywords)
               .c_str())
      .def_static(
          "from_recording",
          [](const std::string& path, const py::object& calibration, std::size_t frames, const std::string& mode,
             const std::string& method, bool keypoints, const py::object& init, const py::object& gravity,
             std::optional<double> tolerance_m, std::optional<double> tolerance_deg,
             const std::optional<std::string>& detector, bool reference_recaptured, int num_threads) {
            ReferenceHandle handle = reference_from_recording(
                path, calibration, frames, {detector, keypoints && init.is_none(), reference_recaptured, num_threads});
            return make_recalibrator(std::move(handle), {mode, method, keypoints, init, gravity, tolerance_m,
                                                         tolerance_deg, num_threads});
          },
          "path"_a, "calibration"_a = py::none(), py::kw_only(), "frames"_a = kDefaultReferenceFrames,
          "mode"_a = to_string(RecalibrationOptions{}.mode), "method"_a = to_string(RecalibrationOptions{}.method),
          "keypoints"_a = true, "init"_a = py::none(), "gravity"_a = py::none(),
          "tolerance_m"_a = py::none(), "tolerance_deg"_a = py::none(), "detector"_a = py::none(),
          "reference_recaptured"_a = false, "num_threads"_a = 1,
          "A Recalibrator on a reference recording, as `recal recalibrate --reference PATH [--calibration FILE]` "
          "builds it (the same results, bit for bit).")
      .def_property_readonly("reference", [](const RecalibratorObject& r) { return r.reference; },
                             "The recal.Reference it uses (share it with a BumpMonitor).")
      .def_property_readonly("calibration", [](const RecalibratorObject& r) {
        return CalibrationObject{r.reference->model->calibration(), ""};
      }, "The anchored calibration it corrects.")
      .def(
          "recalibrate",
          [](const RecalibratorObject& r, const py::object& depth, const py::object& ir, int index) {
            const Frame frame = current_frame(depth, ir, index);
            RecalibrationObject out;
            {
              py::gil_scoped_release unlocked;
              out.result = r.recalibrator->recalibrate(frame);
              out.frame_checksum = frame_checksum(frame);
            }
            out.frame_index = index;
            nlohmann::json j = to_json(out.result);
            j["next_step"] = out.result.accepted ? nlohmann::json() : nlohmann::json(next_step(out.result.reason));
            out.fields = to_python(j).cast<py::dict>();
            return out;
          },
          "depth"_a, "ir"_a = py::none(), py::kw_only(), "index"_a = 0,
          "Recalibrates on the current frame: depth (H, W) uint16 in the reference's camera, ir the same or None. "
          "index: the frame's number, recorded in a calibration written from the result. Returns a "
          "RecalibrationResult; a rejection is its status, never an exception. The GIL is released while it "
          "runs.")
      .def(
          "updated_calibration",
          [](const RecalibratorObject& r, const RecalibrationObject& result, const std::string& current_recording) {
            return CalibrationObject{updated_calibration(r.reference->model->calibration(), result.result.T_world_camera,
                                                         record_of(r, result, current_recording)),
                                     ""};
          },
          "result"_a, py::kw_only(), "current_recording"_a = "",
          "The calibration after an accepted result: the anchored calibration with the new T_world_camera and a "
          "record of what produced it (reference recording, current recording and frame, the motion). Raises "
          "recal.UsageError for a rejected result.")
      .def(
          "write_calibration",
          [](const RecalibratorObject& r, const RecalibrationObject& result, const std::string& path,
             const std::string& current_recording) -> py::object {
            const Calibration updated =
                updated_calibration(r.reference->model->calibration(), result.result.T_world_camera,
                                    record_of(r, result, current_recording));
            std::filesystem::path history;
            {
              py::gil_scoped_release unlocked;
              history = CalibrationStore(path).commit(updated);
            }
            if (history.empty()) return py::none();
            return py::str(history.string());
          },
          "result"_a, "path"_a, py::kw_only(), "current_recording"_a = "",
          "Writes updated_calibration(result) to `path` through the calibration store, as `recal recalibrate --out` "
          "does: atomically, the previous file kept in calibration_history/ beside it. Returns that history entry "
          "(None when there was no previous file). Raises recal.UsageError for a rejected result, "
          "recal.RuntimeFailure when the write fails (the file is then untouched).");

  py::class_<ObservationObject, JsonResult>(
      m, "MonitorObservation",
      "The monitor's decision for one frame: the fields of `recal monitor --json` (frame, state, moved, event, "
      "translation_m, rotation_deg, z_score, agreement, samples, time_ms, ...) as attributes and keys.")
      .def("__repr__", [](const ObservationObject& o) {
        return "recal.MonitorObservation(frame " + std::to_string(o.observation.frame_index) + ", " +
               to_string(o.observation.state) + (o.observation.event ? ", event" : "") + ")";
      });

  py::class_<MonitorObject>(
      m, "BumpMonitor",
      "A cheap per-frame check of whether the camera or the bench moved relative to the reference (under a "
      "millisecond a frame). States: static, suspect, moved (confirmed), settled (quiet after a move: recalibrate "
      "now), occluded.")
      .def(py::init([](const py::object& reference_depth, const py::object& reference_ir,
                       const py::object& calibration, int stride, double min_translation_m, double min_rotation_deg,
                       double significance, int confirm_frames, int quiet_frames, bool reference_recaptured) {
             ReferenceHandle handle =
                 reference_argument(reference_depth, reference_ir, calibration,
                                    {std::nullopt, false, reference_recaptured, 1}, reference_recaptured);
             MonitorOptions options;
             options.stride = stride;
             options.min_translation_m = min_translation_m;
             options.min_rotation_deg = min_rotation_deg;
             options.significance = significance;
             options.confirm_frames = confirm_frames;
             options.quiet_frames = quiet_frames;
             if (stride < 1 || confirm_frames < 1 || quiet_frames < 1) {
               throw Error("stride, confirm_frames and quiet_frames must be at least 1", ErrorKind::kUsage);
             }
             auto monitor = std::make_unique<MonitorObject>();
             monitor->reference = std::move(handle);
             monitor->monitor = std::make_unique<BumpMonitor>(*monitor->reference->model, options);
             return monitor;
           }),
           "reference_depth"_a, "reference_ir"_a = py::none(), "calibration"_a = py::none(), py::kw_only(),
           "stride"_a = 6, "min_translation_m"_a = 0.001, "min_rotation_deg"_a = 0.05, "significance"_a = 6.0,
           "confirm_frames"_a = 2, "quiet_frames"_a = 2, "reference_recaptured"_a = false,
           "reference_depth, reference_ir, calibration: the reference frames and calibration (as for "
           "recal.Reference), or reference_depth = a recal.Reference alone (e.g. recalibrator.reference). "
           "stride: sample every stride-th pixel. A frame moved when its motion exceeds min_translation_m or "
           "min_rotation_deg and `significance` standard deviations of its estimate; confirm_frames moved frames "
           "in a row confirm a move, quiet_frames frames that agree after it mean settled.")
      .def(
          "observe",
          [](MonitorObject& self, const py::object& depth, const py::object& ir, std::optional<int> index) {
            Frame frame = current_frame(depth, ir, index.value_or(0));
            ObservationObject out;
            {
              py::gil_scoped_release unlocked;
              const std::lock_guard<std::mutex> lock(self.mutex);
              if (!index) frame.index = self.next_index;
              out.observation = self.monitor->observe(frame);
              self.next_index = frame.index + 1;
            }
            out.fields = to_python(to_json(out.observation)).cast<py::dict>();
            return out;
          },
          "depth"_a, "ir"_a = py::none(), py::kw_only(), "index"_a = py::none(),
          "Decides for one frame (frames in time order): depth (H, W) uint16, ir the same or None. index: the "
          "frame's number (None: one more than the last). Returns a MonitorObservation. The GIL is released while "
          "it runs.")
      .def(
          "reset",
          [](MonitorObject& self) {
            const std::lock_guard<std::mutex> lock(self.mutex);
            self.monitor->reset();
          },
          "Forgets the move history (re-arms the monitor).")
      .def_property_readonly("samples", [](const MonitorObject& self) { return self.monitor->samples(); },
                             "reference pixels sampled")
      .def_property_readonly("reference", [](const MonitorObject& self) { return self.reference; });
}

}  // namespace recal::python
