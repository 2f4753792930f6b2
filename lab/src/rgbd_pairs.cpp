#include "rgbd_pairs.hpp"

#include <algorithm>
#include <memory>

#include "error_figure.hpp"
#include "scratch_directory.hpp"
#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/lab/csv.hpp"
#include "recal/lab/methods.hpp"
#include "recal/lab/report.hpp"
#include "recal/io/importers.hpp"
#include "recal/io/recording.hpp"
#include "recal/pipeline/recalibrator.hpp"

namespace recal::experiments {
namespace {

namespace fs = std::filesystem;

// One dataset imported as a recording, and the frame pairs (recording indices) to recalibrate.
struct RgbdDataset {
  std::string name;       // as in the CSV
  std::string file_stem;  // of its plot
  std::string selection;  // which pairs and why, for the summary
  std::vector<std::pair<int, int>> pairs;  // reference, current
  std::vector<std::string> frame_names;    // per recording index, as the dataset names its frames
  std::unique_ptr<RecordingReader> recording;
  GroundTruth truth;
};

// The pipeline as shipped, and with point-to-point ICP as its fine stage (the pipeline's dense stage supports the
// methods that need no normals on the current frame).
struct PipelineVariant {
  std::string name;
  RecalibrationOptions options;
};

std::vector<PipelineVariant> pipeline_variants() {
  RecalibrationOptions defaults;
  defaults.mode = MotionMode::kCameraMoved;
  defaults.num_threads = 1;
  RecalibrationOptions icp = defaults;
  icp.method = RegistrationMethod::kIcp;
  return {{"pipeline", defaults}, {"pipeline (icp)", icp}};
}

std::vector<int> seven_scenes_currents(bool quick) {
  if (quick) return {1, 12, 24};
  std::vector<int> v;
  for (int i = 1; i <= 24; ++i) v.push_back(i);
  return v;
}

RgbdDataset import_pairs(const fs::path& input, const fs::path& output, DatasetFormat format, std::string name,
                         std::string file_stem) {
  ImportOptions import;
  import.format = format;
  import_dataset(input, output, import);
  RgbdDataset d;
  d.name = std::move(name);
  d.file_stem = std::move(file_stem);
  d.recording = std::make_unique<RecordingReader>(output);
  const std::optional<GroundTruth> truth = d.recording->ground_truth();
  if (!truth) throw Error(input.string(), "the imported dataset has no ground truth");
  d.truth = *truth;
  return d;
}

std::vector<RgbdDataset> load_datasets(const ExperimentOptions& options, const fs::path& scratch) {
  std::vector<RgbdDataset> datasets;
  RgbdDataset tum = import_pairs(dataset_folder(options, "tum_fr1_xyz_dvo_pairs/case_1"), scratch / "tum",
                                 DatasetFormat::kTumPair, "TUM fr1/xyz", "tum");
  tum.selection = "case_1, prev -> curr (case_2 left out: its current depth image is case_1's, see SOURCE.md)";
  tum.pairs = {{0, 1}};
  tum.frame_names = {"prev", "curr"};
  datasets.push_back(std::move(tum));

  RgbdDataset scenes = import_pairs(dataset_folder(options, "7scenes_tsdf_fusion_sample"), scratch / "7scenes",
                                    DatasetFormat::kSevenScenes, "7-Scenes", "7scenes");
  scenes.selection = options.quick ? "frame 150 as the reference, frames 151, 162 and 174 as current (quick)"
                                   : "frame 150 as the reference, each of frames 151-174 as current";
  for (int current : seven_scenes_currents(options.quick)) scenes.pairs.emplace_back(0, current);
  for (int i = 0; i < static_cast<int>(scenes.recording->frame_count()); ++i) {
    scenes.frame_names.push_back(std::to_string(150 + i));
  }
  datasets.push_back(std::move(scenes));
  return datasets;
}

struct PipelineOutcome {
  RecalibrationResult result;
  PoseError error;
  bool correct = false;
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
};

Eigen::Isometry3d truth_of(const RgbdDataset& d, int index) {
  const FrameTruth* t = d.truth.find(index);
  if (!t) throw Error(d.recording->directory().string(), "no ground truth for frame " + std::to_string(index));
  return t->T_world_camera;
}

std::string pair_name(const RgbdDataset& d, const std::pair<int, int>& p) {
  return d.frame_names[static_cast<std::size_t>(p.first)] + " -> " + d.frame_names[static_cast<std::size_t>(p.second)];
}

plot::Figure pairs_figure(const RgbdDataset& d, const std::vector<PipelineVariant>& variants,
                          const std::vector<std::vector<PipelineOutcome>>& results,
                          const CorrectnessThresholds& ok) {
  ErrorFigure f = make_error_figure(d.name + ": recal's pipeline, frame " + d.frame_names[0] + " -> each frame",
                                    "MSE of the fine stage's pairs (1 cm gate)", "current frame", ok);
  std::vector<double> x;
  for (const auto& p : d.pairs) x.push_back(std::stod(d.frame_names[static_cast<std::size_t>(p.second)]));
  for (std::size_t v = 0; v < variants.size(); ++v) {
    std::vector<double> mse, translation, rotation;
    for (std::size_t i = 0; i < d.pairs.size(); ++i) {
      const PipelineOutcome& o = results[i][v];
      mse.push_back(o.result.fine.mse_m2);
      translation.push_back(o.error.translation_m);
      rotation.push_back(o.error.rotation_deg);
    }
    f.add(variants[v].name, x, mse, translation, rotation);
  }
  // Rejected results: a cross on every panel.
  std::vector<double> rx, rm, rt, rr;
  for (std::size_t i = 0; i < d.pairs.size(); ++i) {
    for (std::size_t v = 0; v < variants.size(); ++v) {
      const PipelineOutcome& o = results[i][v];
      if (o.result.accepted) continue;
      rx.push_back(x[i]);
      rm.push_back(o.result.fine.mse_m2);
      rt.push_back(o.error.translation_m);
      rr.push_back(o.error.rotation_deg);
    }
  }
  f.add("rejected", rx, rm, rt, rr, plot::LineStyle::kNone);
  for (plot::Panel& p : f.figure.panels) {
    p.series.back().marker = plot::Marker::kCross;
    p.series.back().color = plot::Color{30, 30, 30};
    p.series.back().marker_every = 1;
  }
  return f.figure;
}

}  // namespace

std::size_t rgbd_case_count(bool quick) {
  return (1 + seven_scenes_currents(quick).size()) * pipeline_variants().size();
}

RgbdSection run_rgbd_pairs(const ExperimentOptions& options, const fs::path& directory, ProgressTracker& progress) {
  const ScratchDirectory scratch;
  const std::vector<RgbdDataset> datasets = load_datasets(options, scratch.path());
  const std::vector<PipelineVariant> variants = pipeline_variants();
  const CorrectnessThresholds ok{0.01, 1.0};

  RgbdSection section;
  CsvTable csv;
  csv.header = {"dataset",         "pair",           "variant",           "true_translation_m", "true_rotation_deg",
                "accepted",        "reason",         "coarse",            "keypoint_inliers",   "fine_status",
                "fine_criterion",  "iterations",
                "translation_error_m", "rotation_error_deg", "correct",   "accepted_and_wrong", "inlier_rmse_m",
                "time_ms"};
  section.markdown = "\n## RGB-D frame pairs through recal's pipeline\n\n"
                     "Each current frame is recalibrated against the reference frame by the pipeline (camera-moved "
                     "mode: the room is static), as shipped (keypoints where the dataset has an image, then dense "
                     "projective point-to-plane) and with point-to-point ICP as its fine stage. The truth is "
                     "T_reference_current from the datasets' camera poses; correct within " +
                     fixed_text(ok.translation_m * 100, 1) + " cm and " + fixed_text(ok.rotation_deg, 1) +
                     " deg. A rejected result is never used, so the count that matters most is accepted and wrong.\n";

  for (const RgbdDataset& d : datasets) {
    progress.start_stage(d.name + ": " + std::to_string(d.pairs.size()) + " pair(s)");
    // One reference model per reference frame, shared by the pairs and variants (it is immutable).
    std::vector<std::shared_ptr<const ReferenceModel>> references(d.recording->frame_count());
    for (const auto& p : d.pairs) {
      std::shared_ptr<const ReferenceModel>& ref = references[static_cast<std::size_t>(p.first)];
      if (ref) continue;
      Calibration calibration = d.recording->calibration();
      calibration.T_world_camera = truth_of(d, p.first);
      ReferenceOptions reference_options;
      reference_options.keypoints.ransac.seed = options.seed;
      ref = std::make_shared<const ReferenceModel>(calibration, std::vector<Frame>{d.recording->read_frame(p.first)},
                                                   reference_options);
    }
    std::vector<std::vector<PipelineOutcome>> results(d.pairs.size(), std::vector<PipelineOutcome>(variants.size()));
    const std::size_t count = d.pairs.size() * variants.size();
    run_cases(count, options.num_threads, progress, [&](std::size_t k) {
      const std::size_t i = k / variants.size(), v = k % variants.size();
      const auto& p = d.pairs[i];
      const Recalibrator recalibrator(references[static_cast<std::size_t>(p.first)], variants[v].options);
      PipelineOutcome& o = results[i][v];
      o.truth = truth_of(d, p.first).inverse() * truth_of(d, p.second);
      o.result = recalibrator.recalibrate(d.recording->read_frame(p.second));
      o.error = pose_error(o.result.T_reference_current, o.truth);
      o.correct = is_correct(o.error, ok);
    });
    section.cases += count;

    std::vector<std::vector<std::string>> summary_rows, pair_rows;
    for (std::size_t v = 0; v < variants.size(); ++v) {
      std::size_t accepted = 0, correct = 0, accepted_wrong = 0;
      std::vector<double> t_err, r_err, time;
      for (std::size_t i = 0; i < d.pairs.size(); ++i) {
        const PipelineOutcome& o = results[i][v];
        accepted += o.result.accepted;
        correct += o.correct;
        accepted_wrong += o.result.accepted && !o.correct;
        if (o.result.accepted) {
          t_err.push_back(o.error.translation_m * 1000);
          r_err.push_back(o.error.rotation_deg);
        }
        time.push_back(o.result.timings.total_ms);
      }
      const std::string n = "/" + std::to_string(d.pairs.size());
      summary_rows.push_back({variants[v].name, std::to_string(accepted) + n, std::to_string(correct) + n,
                              std::to_string(accepted_wrong), fixed_text(median(t_err), 1),
                              fixed_text(median(r_err), 2), fixed_text(median(time), 0)});
    }
    for (std::size_t i = 0; i < d.pairs.size(); ++i) {
      const PipelineOutcome& first = results[i][0];
      std::vector<std::string> row = {pair_name(d, d.pairs[i]),
                                      fixed_text(first.truth.translation().norm() * 1000, 1) + " mm, " +
                                          fixed_text(rad_to_deg(rotation_angle_rad(first.truth)), 2) + " deg"};
      for (std::size_t v = 0; v < variants.size(); ++v) {
        const PipelineOutcome& o = results[i][v];
        const RecalibrationResult& r = o.result;
        row.push_back((r.accepted ? std::string("accepted") : "rejected: " + to_string(r.reason)) + ", " +
                      fixed_text(o.error.translation_m * 1000, 1) + " mm, " + fixed_text(o.error.rotation_deg, 2) +
                      " deg");
        csv.add_row({d.name, pair_name(d, d.pairs[i]), variants[v].name, csv_number(o.truth.translation().norm()),
                     csv_number(rad_to_deg(rotation_angle_rad(o.truth))), r.accepted ? "1" : "0", to_string(r.reason),
                     to_string(r.coarse_source), std::to_string(r.keypoint_inliers), to_string(r.fine.status),
                     to_string(r.fine.criterion), std::to_string(r.fine.iterations), csv_number(o.error.translation_m),
                     csv_number(o.error.rotation_deg), o.correct ? "1" : "0",
                     r.accepted && !o.correct ? "1" : "0", csv_number(r.fine.inlier_rmse_m),
                     csv_number(r.timings.total_ms)});
      }
      pair_rows.push_back(row);
    }

    section.markdown += "\n### " + d.name + "\n\nSelection: " + d.selection + ".\n\n";
    section.markdown += markdown_table({"variant", "accepted", "correct", "accepted and wrong",
                                        "median translation error when accepted [mm]",
                                        "median rotation error when accepted [deg]", "median time [ms]"},
                                       summary_rows);
    std::vector<std::string> header = {"pair", "true motion"};
    for (const PipelineVariant& v : variants) header.push_back(v.name + ": verdict, translation / rotation error");
    section.markdown += "\n" + markdown_table(header, pair_rows);
    if (d.pairs.size() > 1) {
      const std::string plot_file = "pipeline_" + d.file_stem + ".png";
      plot::write_figure_png(pairs_figure(d, variants, results, ok), directory / plot_file);
      section.files.push_back(directory / plot_file);
      section.markdown += "\n![" + d.name + "](" + plot_file + ")\n";
    }
  }
  write_csv(csv, directory / "real_pipeline.csv");
  section.files.push_back(directory / "real_pipeline.csv");
  return section;
}

}  // namespace recal::experiments
