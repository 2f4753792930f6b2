#include "recal/lab/generalization.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>

#include "case_runner.hpp"
#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/geometry/backproject.hpp"
#include "recal/io/importers.hpp"
#include "recal/io/point_cloud_io.hpp"
#include "recal/io/recording.hpp"
#include "recal/lab/csv.hpp"
#include "recal/lab/report.hpp"
#include "recal/pipeline/recalibrator.hpp"
#include "recal/sim/procedural_cell.hpp"
#include "recal/sim/random.hpp"
#include "recal/sim/reseen_frame.hpp"
#include "scratch_directory.hpp"
#include "sim_common.hpp"

namespace recal::experiments {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// What a case's verdict must be.
enum class Expectation {
  kRight,       ///< accepted, within the family's tolerance (or refused, where the frames cannot pin the truth)
  kDegenerate,  ///< refused as degenerate (the geometry leaves a direction free by construction)
};

// One case: a reference and a current frame of one camera, and the truth.
struct Case {
  std::string family;
  std::string id;  // what reproduces it: dataset frame, seed, bump
  Expectation expectation = Expectation::kRight;
  double max_translation_error_m = 0.005;
  double max_rotation_error_deg = 0.25;
  Calibration calibration;
  std::vector<Frame> reference;
  Frame current;
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();  // T_reference_current
  /// Simulated cells: the mode the truth is the pose of (the camera's against the room, or the bench's), in which
  /// the verdict is also asked about the truth itself (Recalibrator::judge_pose): whether the frames can pin it.
  std::optional<MotionMode> truth_mode;
  /// The truth is exact (simulated, re-seen), so the verdict on it says what the frames can pin; a dataset's own
  /// truth is itself off by more than the bounds, and the verdict on it says only how well the depth agrees there.
  bool exact_truth = true;
};

// A family: how many cases and how to make the i-th (cases are made on the worker threads, one at a time).
struct Family {
  std::string name;
  std::size_t count = 0;
  std::function<Case(std::size_t)> make;
};

// The tolerances the verdict is run at: the library's default (a cell that needs 1 mm / 0.05 deg), and the accuracy
// the families' success is judged by (a cell that needs 5 mm / 0.25 deg, set in calibration.json).
const PoseTolerance kDefaultTolerance{};
const PoseTolerance kCellTolerance{0.005, 0.25};

std::string tolerance_text(const PoseTolerance& t) {
  return mm_text(t.translation_m, 0) + " mm / " + fixed_text(t.rotation_deg, 2) + " deg";
}

// One run of a case through the Recalibrator, with or without IR, at one tolerance.
struct Run {
  std::string family, id;
  bool ir = false;
  PoseTolerance tolerance;
  Expectation expectation = Expectation::kRight;
  double max_translation_error_m = 0, max_rotation_error_deg = 0;
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  RecalibrationResult result;
  std::optional<RecalibrationResult> at_truth;  // the verdict on the true pose itself (Case::truth_mode)
  bool exact_truth = true;                       // Case::exact_truth
  double translation_error_m = 0, rotation_error_deg = 0;
  double workspace_error_m = 0;  // the error's displacement of the point the bound is stated at
  double reference_ms = 0;

  bool within() const {
    return translation_error_m <= max_translation_error_m && rotation_error_deg <= max_rotation_error_deg;
  }
  /// Whether the frames pin the true pose to the tolerance: the 95 % bounds the verdict states at the truth itself
  /// are within it (a camera that sees the bench top and one edge cannot tell a slide along the edge, wherever a
  /// search ends). Where they are not, a refusal is as right as a right pose.
  bool pinned_at_truth() const {
    return !at_truth || !exact_truth || (at_truth->translation_bound_m <= tolerance.translation_m &&
                         at_truth->rotation_bound_deg <= tolerance.rotation_deg);
  }
  bool success() const {
    if (expectation == Expectation::kDegenerate) return !result.accepted && result.reason == RejectReason::kDegenerate;
    if (!pinned_at_truth()) return !result.accepted || within();
    return result.accepted && within();
  }
  bool accepted_wrong() const { return result.accepted && !within(); }
  // Each bound holds 95 % of the errors on its own; both at once, about 90 %.
  bool translation_within_bound() const { return workspace_error_m <= result.translation_bound_m; }
  bool rotation_within_bound() const { return rotation_error_deg <= result.rotation_bound_deg; }
};

// ---------------------------------------------------------------------------------------------------------------
// Real frames.

// A shared dataset imported into the scratch directory.
struct ImportedDataset {
  std::string name;
  std::unique_ptr<RecordingReader> recording;
};

ImportedDataset import(const fs::path& input, const fs::path& output, DatasetFormat format, std::string name,
                       std::optional<std::size_t> max_frames = std::nullopt) {
  ImportOptions import;
  import.format = format;
  import.max_frames = max_frames;
  import_dataset(input, output, import);
  return {std::move(name), std::make_unique<RecordingReader>(output)};
}

std::vector<ImportedDataset> import_real(const ExperimentOptions& options, const fs::path& scratch) {
  std::vector<ImportedDataset> d;
  d.push_back(import(dataset_folder(options, "7scenes_tsdf_fusion_sample"), scratch / "7scenes",
                     DatasetFormat::kSevenScenes, "7-Scenes"));
  d.push_back(import(dataset_folder(options, "tum_fr1_xyz_dvo_pairs/case_1"), scratch / "tum", DatasetFormat::kTumPair,
                     "TUM fr1/xyz"));
  d.push_back(import(dataset_folder(options, "open3d_redwood_livingroom1_sample"), scratch / "redwood",
                     DatasetFormat::kRedwood, "Redwood living room"));
  d.push_back(import(dataset_folder(options, "azure_kinect_pyk4a_recording") / "recording.mkv", scratch / "azure",
                     DatasetFormat::kAzureMkv, "Azure Kinect", 4));
  return d;
}

// The bumps real frames are re-seen from: small and large, as the two ranges a knocked camera falls in.
const sim::BumpRange kSmallBump{0.015, 0.05, deg_to_rad(0.6), deg_to_rad(3.0)};
const sim::BumpRange kLargeBump{0.09, 0.19, deg_to_rad(1.5), deg_to_rad(10.0)};

// T_reference_current of a camera bumped about its own centre by `bump` (translation and rotation in the camera's
// axes: a real frame has no world the bump could be stated in).
Eigen::Isometry3d camera_bump(const sim::Motion& bump) {
  return bump.apply(Eigen::Isometry3d::Identity());
}

Family reseen_family(const ImportedDataset& dataset, bool quick) {
  const std::size_t frames = dataset.recording->frame_count();
  const std::vector<std::size_t> picks = [&] {
    std::vector<std::size_t> p;
    const std::size_t wanted = quick ? 1 : std::min<std::size_t>(4, frames);
    for (std::size_t k = 0; k < wanted; ++k) p.push_back(k * frames / wanted);
    return p;
  }();
  const std::size_t seeds = quick ? 1 : 3, ranges = quick ? 1 : 2;
  Family f;
  f.name = "re-seen " + dataset.name;
  f.count = picks.size() * ranges * seeds;
  const RecordingReader* recording = dataset.recording.get();
  f.make = [recording, picks, seeds, ranges, name = f.name](std::size_t i) {
    const std::size_t frame = picks[i / (ranges * seeds)];
    const bool large = (i / seeds) % ranges == 1;
    const std::uint64_t seed = 1 + i % seeds;
    Case c;
    c.family = name;
    c.calibration = recording->calibration();
    c.reference = {recording->read_frame(recording->frame_indices()[frame])};
    const sim::Motion bump = sim::random_bump(large ? kLargeBump : kSmallBump, sim::hash_keys(seed, frame, large));
    c.truth = camera_bump(bump);
    sim::ReseenOptions warp;
    warp.seed = seed;
    c.current = sim::reseen_frame(c.reference.front(), c.calibration, c.truth, warp);
    c.id = "frame " + std::to_string(c.reference.front().index) + ", " + (large ? "large" : "small") + " bump seed " +
           std::to_string(seed);
    return c;
  };
  return f;
}

// Real pairs with the dataset's own truth: TUM's motion capture (good to millimetres), 7-Scenes' KinectFusion poses
// (about a centimetre and half a degree).
Family dataset_pairs_family(const ImportedDataset& seven_scenes, const ImportedDataset& tum, bool quick) {
  Family f;
  f.name = "dataset pairs";
  const std::vector<int> currents = quick ? std::vector<int>{1} : [] {
    std::vector<int> v;
    for (int k = 1; k <= 24; ++k) v.push_back(k);
    return v;
  }();
  f.count = 1 + currents.size();
  const RecordingReader* scenes = seven_scenes.recording.get();
  const RecordingReader* pair = tum.recording.get();
  f.make = [scenes, pair, currents, name = f.name](std::size_t i) {
    const RecordingReader& r = i == 0 ? *pair : *scenes;
    const int current = i == 0 ? 1 : currents[i - 1];
    const std::optional<GroundTruth> truth = r.ground_truth();
    if (!truth || !truth->find(0) || !truth->find(current)) {
      throw Error(r.directory().string(), "the imported dataset has no ground truth for its pair");
    }
    Case c;
    c.family = name;
    c.calibration = r.calibration();
    c.reference = {r.read_frame(r.frame_indices()[0])};
    c.current = r.read_frame(r.frame_indices()[static_cast<std::size_t>(current)]);
    c.truth = truth->find(0)->T_world_camera.inverse() * truth->find(current)->T_world_camera;
    if (i > 0) {
      c.max_translation_error_m = 0.015;
      c.max_rotation_error_deg = 0.75;
    }
    c.truth_mode = MotionMode::kCameraMoved;  // how well the depth agrees at the dataset's truth is reported
    c.exact_truth = false;
    c.id = i == 0 ? "TUM fr1/xyz case_1" : "7-Scenes 150 -> " + std::to_string(150 + current);
    return c;
  };
  return f;
}

// ---------------------------------------------------------------------------------------------------------------
// Procedural cells.

Case cell_case(const std::string& family, const sim::ProceduralCell& cell, const sim::CellEvents& events,
               std::string id) {
  const sim::ScenarioResult s = sim::cell_scenario(cell, events);
  Case c;
  c.family = family;
  c.id = std::move(id);
  c.calibration = s.reference.calibration;
  c.reference = frames_of(s.reference);
  c.current = s.current.frames.front().frame;
  c.truth = s.T_reference_current;
  return c;
}

Family procedural_family(bool quick) {
  Family f;
  f.name = "procedural cells";
  f.count = quick ? 2 : 40;
  f.make = [name = f.name](std::size_t i) {
    const std::uint64_t seed = 1000 + i;
    const sim::ProceduralCell cell = sim::procedural_cell(sim::CellFamily::kWorkCell, seed);
    sim::CellEvents events;
    events.seed = seed;
    const bool shift = i % 2 == 1;
    if (shift) {
      events.bench_motion = sim::random_bench_shift(seed);
    } else {
      events.camera_motion = sim::random_bump({0.0, 0.20, 0.0, deg_to_rad(10.0)}, seed);
    }
    Case c = cell_case(name, cell, events,
                       "cell " + std::to_string(seed) + (shift ? ", bench shift" : ", camera bump") + ": " +
                           cell.description);
    c.truth_mode = shift ? MotionMode::kBenchMoved : MotionMode::kCameraMoved;
    return c;
  };
  return f;
}

Family unmoved_family(bool quick) {
  Family f;
  f.name = "unmoved cells";
  f.count = quick ? 1 : 12;
  f.make = [name = f.name](std::size_t i) {
    const std::uint64_t seed = 2000 + i;
    sim::CellEvents events;
    events.seed = seed;
    events.people_reference = i % 3 != 0;
    Case c = cell_case(name, sim::procedural_cell(sim::CellFamily::kWorkCell, seed), events,
                       "cell " + std::to_string(seed) + " unmoved");
    c.max_translation_error_m = 0.0003;
    c.truth_mode = MotionMode::kCameraMoved;
    return c;
  };
  return f;
}

Family degenerate_family(bool quick) {
  const std::vector<sim::CellFamily> kinds = {sim::CellFamily::kFlatTable, sim::CellFamily::kFloorOnly,
                                              sim::CellFamily::kExtrusion};
  Family f;
  f.name = "degenerate cells";
  f.count = kinds.size() * (quick ? 1 : 4);
  f.make = [name = f.name, kinds](std::size_t i) {
    const std::uint64_t seed = 3000 + i;
    const sim::ProceduralCell cell = sim::procedural_cell(kinds[i % kinds.size()], seed);
    sim::CellEvents events;
    events.seed = seed;
    events.camera_motion = sim::random_bump({0.01, 0.05, deg_to_rad(0.5), deg_to_rad(3.0)}, seed);
    Case c = cell_case(name, cell, events, cell.label + " " + std::to_string(seed));
    c.expectation = Expectation::kDegenerate;
    return c;
  };
  return f;
}

Family rearranged_family(bool quick) {
  Family f;
  f.name = "rearranged benches";
  f.count = quick ? 1 : 16;
  f.make = [name = f.name](std::size_t i) {
    // Cells with objects to rearrange: the generator's seeds from 4000 on, skipping empty benches.
    for (std::uint64_t seed = 4000 + 97 * i;; ++seed) {
      const sim::ProceduralCell cell = sim::procedural_cell(sim::CellFamily::kWorkCell, seed);
      if (cell.objects < 2) continue;
      sim::CellEvents events;
      events.seed = seed;
      events.rearrangement = sim::rearrange_bench(cell, seed);
      const bool bumped = i % 2 == 0;
      if (bumped) events.camera_motion = sim::random_bump({0.0, 0.05, 0.0, deg_to_rad(3.0)}, seed);
      Case c = cell_case(name, cell, events,
                         "cell " + std::to_string(seed) + (bumped ? ", bumped, " : ", not bumped, ") +
                             events.rearrangement->description);
      c.truth_mode = MotionMode::kCameraMoved;  // the moved objects disagree there, so only the room and bench count
      return c;
    }
  };
  return f;
}

// ---------------------------------------------------------------------------------------------------------------

Frame without_ir(Frame frame) {
  frame.ir.reset();
  frame.color.reset();
  return frame;
}

bool has_keypoint_image(const Frame& frame) { return frame.ir.has_value() || frame.color.has_value(); }

// The case with or without IR, one reference model, the verdict at each tolerance.
std::vector<Run> run_case(const Case& c, bool ir, int num_threads) {
  Run run;
  run.family = c.family;
  run.id = c.id;
  run.ir = ir;
  run.expectation = c.expectation;
  run.max_translation_error_m = c.max_translation_error_m;
  run.max_rotation_error_deg = c.max_rotation_error_deg;
  run.truth = c.truth;
  run.exact_truth = c.exact_truth;
  std::vector<Frame> reference = c.reference;
  Frame current = c.current;
  if (!ir) {
    for (Frame& f : reference) f = without_ir(std::move(f));
    current = without_ir(std::move(current));
  }
  ReferenceOptions reference_options;
  reference_options.num_threads = num_threads;
  const auto start = Clock::now();
  const auto model = std::make_shared<const ReferenceModel>(c.calibration, reference, reference_options);
  run.reference_ms = ms_since(start);
  std::vector<Run> runs;
  for (const PoseTolerance& tolerance : {kDefaultTolerance, kCellTolerance}) {
    RecalibrationOptions options;
    options.num_threads = num_threads;
    options.verdict.tolerance = tolerance;
    run.tolerance = tolerance;
    const Recalibrator recalibrator(model, options);
    recalibrator.prepare_searches();  // as a monitor does at start: the times are a recalibration's own
    run.result = recalibrator.recalibrate(current);
    if (c.truth_mode) run.at_truth = recalibrator.judge_pose(current, c.truth, *c.truth_mode);
    run.translation_error_m = translation_distance_m(run.result.T_reference_current, c.truth);
    run.rotation_error_deg = rad_to_deg(rotation_distance_rad(run.result.T_reference_current, c.truth));
    const Eigen::Isometry3d error = run.result.T_reference_current * c.truth.inverse();
    const Eigen::Vector3d& point = run.result.uncertainty.point;
    run.workspace_error_m = (error * point - point).norm();
    runs.push_back(run);
  }
  return runs;
}

std::string percent(std::size_t part, std::size_t whole) {
  return whole ? fixed_text(100.0 * static_cast<double>(part) / static_cast<double>(whole), 1) + " %" : "-";
}

std::string expectation_text(Expectation e) {
  switch (e) {
    case Expectation::kRight: return "accepted and right";
    case Expectation::kDegenerate: return "refused as degenerate";
  }
  return "?";
}

std::string markdown(const std::vector<Run>& runs, const std::vector<Family>& families, const ExperimentOptions& options,
                     double wall_s) {
  std::string md = "# generalization: the verdict on data recal's built-in scenes did not make\n\n";
  md += std::to_string(runs.size()) + " recalibrations (seed " + std::to_string(options.seed) +
        (options.quick ? ", quick" : "") +
        "): each case through the Recalibrator's defaults (auto mode, NICP, one thread), with IR keypoints where "
        "the frames have IR or colour, and again with depth alone; each with the verdict at the default tolerance "
        "(a cell that needs " + tolerance_text(kDefaultTolerance) + ") and at " + tolerance_text(kCellTolerance) +
        " (a cell that needs what success is judged by). Success: accepted within the family's "
        "tolerance (5 mm / 0.25 deg; unmoved cells 0.3 mm; 7-Scenes pairs 15 mm / 0.75 deg, its truth being good to "
        "about 1 cm), or, for degenerate cells, refused as `degenerate`; for a simulated case where the verdict's "
        "95 % bounds at the true pose itself exceed the tolerance (the frames cannot pin it: `not pinned at the "
        "truth`, listed below), a refusal or a right pose. Rearranged benches: the truth is the camera's motion against the room "
        "and the bench, which the moved objects do not share. Within the bound: the true error at the "
        "workspace's centre within the verdict's reported 95 % translation bound, and the rotation error within its "
        "95 % rotation bound (each on its own; the dataset pairs' truth is itself off by more than the bounds, so "
        "there the share says nothing about them). The run took " +
        fixed_text(wall_s, 0) + " s wall.\n\n";

  std::vector<std::vector<std::string>> table;
  std::map<std::string, std::size_t> all_reasons;
  for (const Family& family : families) {
    for (const auto& [ir, tolerance] : {std::pair{true, kDefaultTolerance}, std::pair{true, kCellTolerance},
                                        std::pair{false, kDefaultTolerance}, std::pair{false, kCellTolerance}}) {
      std::vector<const Run*> rows;
      for (const Run& r : runs) {
        if (r.family == family.name && r.ir == ir && r.tolerance.translation_m == tolerance.translation_m) {
          rows.push_back(&r);
        }
      }
      if (rows.empty()) continue;
      std::size_t success = 0, wrong = 0, rejected = 0, rejected_right = 0, accepted = 0, t_in_bound = 0,
                  r_in_bound = 0, unpinned = 0;
      std::vector<double> t, rot, time;
      std::map<std::string, std::size_t> reasons;
      for (const Run* r : rows) {
        success += r->success();
        wrong += r->accepted_wrong();
        unpinned += !r->pinned_at_truth();
        rejected += !r->result.accepted;
        rejected_right += !r->result.accepted && r->within() && r->expectation != Expectation::kDegenerate;
        time.push_back(r->result.timings.total_ms);
        if (r->result.accepted) {
          ++accepted;
          t_in_bound += r->translation_within_bound();
          r_in_bound += r->rotation_within_bound();
          t.push_back(r->translation_error_m);
          rot.push_back(r->rotation_error_deg);
        } else {
          ++reasons[to_string(r->result.reason)];
        }
      }
      std::string reason_text;
      for (const auto& [reason, n] : reasons) {
        reason_text += (reason_text.empty() ? "" : ", ") + reason + " " + std::to_string(n);
        all_reasons[reason] += n;
      }
      table.push_back({family.name, ir ? "IR or colour" : "depth only", tolerance_text(tolerance),
                       expectation_text(rows.front()->expectation), std::to_string(rows.size()),
                       rows.front()->at_truth && rows.front()->exact_truth ? std::to_string(unpinned) : "-",
                       percent(success, rows.size()),
                       wrong ? "**" + std::to_string(wrong) + "**" : "0", std::to_string(rejected_right),
                       reason_text.empty() ? "-" : reason_text,
                       accepted ? percent(t_in_bound, accepted) + " / " + percent(r_in_bound, accepted) : "-",
                       t.empty() ? "-" : mm_text(percentile(t, 50), 3) + " / " + mm_text(percentile(t, 100), 3),
                       rot.empty() ? "-" : fixed_text(percentile(rot, 50), 4) + " / " + fixed_text(percentile(rot, 100), 4),
                       fixed_text(percentile(time, 50), 1) + " / " + fixed_text(percentile(time, 95), 1)});
    }
  }
  md += "## Per family\n\n";
  md += markdown_table({"family", "keypoints", "tolerance", "expected", "runs", "not pinned at the truth", "success",
                        "accepted and wrong",
                        "rejected although right", "rejections by reason",
                        "accepted within the 95 % bound: translation / rotation",
                        "t error median / max [mm]", "R error median / max [deg]", "time median / p95 [ms]"},
                       table);

  md += "\n## Accepted and wrong\n\n";
  table.clear();
  for (const Run& r : runs) {
    if (!r.accepted_wrong()) continue;
    table.push_back({r.family, r.id, r.ir ? "IR or colour" : "depth only", tolerance_text(r.tolerance),
                     mm_text(r.translation_error_m, 2), fixed_text(r.rotation_error_deg, 3), to_string(r.result.mode),
                     to_string(r.result.coarse_source),
                     r.at_truth ? fixed_text(100 * r.at_truth->consistency.agreement(), 1) + " % / " +
                                      fixed_text(100 * r.result.consistency.agreement(), 1) + " %"
                                : "-",
                     r.result.explanation});
  }
  md += table.empty() ? "None.\n"
                      : markdown_table({"family", "case", "keypoints", "tolerance", "t error [mm]", "R error [deg]", "mode",
                                        "coarse", "depth agreement at the truth / at the pose", "explanation"},
                                       table);

  md += "\n## Not pinned at the truth\n\n";
  md += "Simulated cases where the 95 % bounds of the verdict on the true pose itself (Recalibrator::judge_pose, in "
        "the mode the truth is the pose of: the camera's, or the bench's for a bench shift) exceed the tolerance: "
        "what the camera sees cannot pin the pose to it wherever a search ends, so a refusal counts as success "
        "there, and an accepted pose must still be right.\n\n";
  table.clear();
  for (const Run& r : runs) {
    if (r.pinned_at_truth()) continue;
    table.push_back({r.family, r.id, r.ir ? "IR or colour" : "depth only", tolerance_text(r.tolerance),
                     r.result.accepted ? "accepted" : to_string(r.result.reason),
                     "+-" + mm_text(r.at_truth->translation_bound_m, 2) + " mm / +-" +
                         fixed_text(r.at_truth->rotation_bound_deg, 3) + " deg: " + r.at_truth->explanation});
  }
  md += table.empty() ? "None.\n"
                      : markdown_table({"family", "case", "keypoints", "tolerance", "verdict", "the verdict at the truth"},
                                       table);

  md += "\n## Rejected although right\n\n";
  table.clear();
  for (const Run& r : runs) {
    if (r.result.accepted || !r.within() || r.expectation == Expectation::kDegenerate) continue;
    table.push_back({r.family, r.id, r.ir ? "IR or colour" : "depth only", tolerance_text(r.tolerance),
                     mm_text(r.translation_error_m, 2), fixed_text(r.rotation_error_deg, 3), to_string(r.result.reason),
                     r.result.explanation});
  }
  md += table.empty() ? "None.\n"
                      : markdown_table({"family", "case", "keypoints", "tolerance", "t error [mm]", "R error [deg]", "reason",
                                        "explanation"},
                                       table);
  return md;
}

// ---------------------------------------------------------------------------------------------------------------
// The cases for the peers: the same frames as clouds another library can read.

// Every second pixel of every second row of a frame's valid depth, camera frame [m]: a few centimetres' voxels,
// which point-to-plane peers register at, keep the same points.
PointCloud peer_cloud(const Backprojector& lens, const Frame& frame) {
  PointCloud organized;
  lens.backproject(frame.depth, organized);
  PointCloud cloud;
  for (std::size_t v = 0; v < organized.height; v += 2) {
    for (std::size_t u = 0; u < organized.width; u += 2) {
      const std::size_t i = v * organized.width + u;
      if (organized.is_valid(i)) cloud.push_back(organized.points[i]);
    }
  }
  return cloud;
}

// DIR/NNN/reference.ply (the first reference frame), current.ply and case.json (family, id, what success means,
// the truth T_reference_current as a row-major 4x4).
void export_case(const Case& c, std::size_t index, const fs::path& directory) {
  char name[16];
  std::snprintf(name, sizeof name, "%03zu", index);
  const fs::path dir = directory / name;
  fs::create_directories(dir);
  const Backprojector lens(c.calibration);
  write_ply(dir / "reference.ply", peer_cloud(lens, c.reference.front()));
  write_ply(dir / "current.ply", peer_cloud(lens, c.current));
  nlohmann::json truth = nlohmann::json::array();
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < 4; ++col) truth.push_back(c.truth.matrix()(row, col));
  }
  const nlohmann::json json = {{"family", c.family},
                               {"case", c.id},
                               {"expected", expectation_text(c.expectation)},
                               {"max_translation_error_m", c.max_translation_error_m},
                               {"max_rotation_error_deg", c.max_rotation_error_deg},
                               {"has_ir", has_keypoint_image(c.current)},
                               {"T_reference_current", truth}};
  std::ofstream(dir / "case.json") << json.dump(2) << '\n';
}

}  // namespace

ExperimentOutput run_generalization(const ExperimentOptions& options, const std::filesystem::path& directory) {
  const ScratchDirectory scratch;
  const std::vector<ImportedDataset> real = import_real(options, scratch.path());
  std::vector<Family> families;
  for (const ImportedDataset& d : real) families.push_back(reseen_family(d, options.quick));
  families.push_back(procedural_family(options.quick));
  families.push_back(unmoved_family(options.quick));
  families.push_back(degenerate_family(options.quick));
  families.push_back(rearranged_family(options.quick));
  families.push_back(dataset_pairs_family(real[0], real[1], options.quick));

  std::vector<std::pair<std::size_t, std::size_t>> cases;  // (family, index)
  for (std::size_t f = 0; f < families.size(); ++f) {
    for (std::size_t i = 0; i < families[f].count; ++i) cases.emplace_back(f, i);
  }
  ProgressTracker progress(options.progress, "generalization", cases.size());
  progress.start_stage("make each case, recalibrate with and without IR");
  std::vector<std::vector<Run>> results(cases.size());
  const auto start = Clock::now();
  run_cases(cases.size(), options.num_threads, progress, [&](std::size_t k) {
    const Case c = families[cases[k].first].make(cases[k].second);
    if (!options.export_cases.empty()) export_case(c, k, options.export_cases);
    for (const bool ir : {true, false}) {
      if (ir && !has_keypoint_image(c.current)) continue;
      for (Run& run : run_case(c, ir, 1)) results[k].push_back(std::move(run));
    }
  });
  const double wall_s = ms_since(start) / 1e3;
  std::vector<Run> runs;
  for (auto& r : results) runs.insert(runs.end(), r.begin(), r.end());

  ExperimentOutput output;
  output.directory = directory;
  output.cases = runs.size();
  CsvTable csv;
  csv.header = {"family", "case", "keypoints", "tolerance_m", "tolerance_deg", "expected", "accepted", "reason", "success", "accepted_wrong", "truth_reason", "truth_agreement",
                "true_translation_m", "true_rotation_deg", "translation_error_m", "rotation_error_deg",
                "workspace_error_m", "translation_bound_m", "rotation_bound_deg", "translation_within_bound",
                "rotation_within_bound", "mode",
                "coarse_source", "wide_stage", "second_search_distance_m", "second_search_consistent_share",
                "second_search_chi_square_increase", "bench_chi_square_increase", "agreeing_patches", "total_ms",
                "prepare_ms", "coarse_ms", "mode_ms", "fine_ms", "verdict_ms", "reference_ms", "explanation"};
  for (const Run& r : runs) {
    const RecalibrationResult& x = r.result;
    csv.add_row({r.family, r.id, r.ir ? "keypoints" : "depth", csv_number(r.tolerance.translation_m),
                 csv_number(r.tolerance.rotation_deg), expectation_text(r.expectation), x.accepted ? "1" : "0",
                 to_string(x.reason), r.success() ? "1" : "0", r.accepted_wrong() ? "1" : "0",
                 r.at_truth ? to_string(r.at_truth->reason) : "",
                 r.at_truth ? csv_number(r.at_truth->consistency.agreement()) : "",
                 csv_number(r.truth.translation().norm()), csv_number(rad_to_deg(rotation_angle_rad(r.truth))),
                 csv_number(r.translation_error_m), csv_number(r.rotation_error_deg), csv_number(r.workspace_error_m),
                 csv_number(x.translation_bound_m), csv_number(x.rotation_bound_deg),
                 r.translation_within_bound() ? "1" : "0", r.rotation_within_bound() ? "1" : "0",
                 to_string(x.mode), to_string(x.coarse_source), x.wide_stage ? "1" : "0", csv_number(x.second_search_distance_m),
                 csv_number(x.second_search_consistent_share),
                 csv_number(x.second_search_chi_square_increase), csv_number(x.bench_chi_square_increase),
                 std::to_string(x.agreeing_patches), csv_number(x.timings.total_ms),
                 csv_number(x.timings.prepare_ms), csv_number(x.timings.coarse_ms), csv_number(x.timings.mode_ms),
                 csv_number(x.timings.fine_ms), csv_number(x.timings.verdict_ms), csv_number(r.reference_ms),
                 x.explanation});
  }
  write_csv(csv, directory / "generalization.csv");
  output.files.push_back(directory / "generalization.csv");
  write_text_file(directory / "summary.md", markdown(runs, families, options, wall_s));
  output.summary = directory / "summary.md";
  output.files.push_back(output.summary);
  return output;
}

}  // namespace recal::experiments
