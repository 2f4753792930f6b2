#include "recal/lab/monitor_soak.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "case_runner.hpp"
#include "recal/lab/csv.hpp"
#include "recal/lab/plot.hpp"
#include "recal/lab/report.hpp"
#include "recal/pipeline/bump_monitor.hpp"
#include "recal/sim/builtin_scenes.hpp"
#include "recal/sim/scenario.hpp"

namespace recal::experiments {

namespace {

using plot::Figure;
using plot::Panel;
using plot::Scale;
using plot::Series;

// Camera bumps at the detection target (2 mm along each axis, 0.1 degree about each, and the two together), then
// larger ones, beyond the monitor's linear estimate, including slides along the floor and bench top.
const std::vector<std::string> kBumps = {"tx=0.002",  "ty=0.002",   "tz=0.002",         "rx_deg=0.1",
                                         "ry_deg=0.1", "rz_deg=0.1", "tx=0.002,rz_deg=0.1", "tx=0.05",
                                         "ty=0.05",   "rx_deg=5",   "tx=0.2,rz_deg=10"};

struct FrameRow {
  std::size_t stream = 0;
  int frame = 0;
  MonitorObservation observation;
};

struct BumpRow {
  std::string bump;
  std::uint64_t seed = 0;
  int confirmed_at = 0;  // 1-based frame of the event; 0: not confirmed within the stream
  int moved_frames = 0;
  std::vector<double> z_scores;
};

// The monitor on one simulated stream: the reference model from the still reference's first frame (keypoints are
// not needed), then every current frame in order.
std::vector<MonitorObservation> watch(const std::string& scenario, const std::string& variant, std::uint64_t seed,
                                      int frames) {
  sim::ScenarioSpec spec = sim::scenario_spec(scenario, variant, seed);
  spec.frames = frames;
  spec.people_current = true;
  const sim::ScenarioResult s = sim::run_scenario(sim::builtin_scene(spec.scene), spec);
  ReferenceOptions reference_options;
  reference_options.prepare_keypoints = false;
  const auto reference = std::make_shared<const ReferenceModel>(s.reference.calibration,
                                                                std::vector<Frame>{s.reference.frames[0].frame},
                                                                reference_options);
  BumpMonitor monitor(reference);
  std::vector<MonitorObservation> observations;
  for (const sim::SimulatedFrame& f : s.current.frames) observations.push_back(monitor.observe(f.frame));
  return observations;
}

// Sorted values against their rank fraction: a distribution read as a curve.
Series distribution(const std::string& label, std::vector<double> values) {
  std::sort(values.begin(), values.end());
  Series s;
  s.label = label;
  for (std::size_t i = 0; i < values.size(); ++i) {
    s.x.push_back(100.0 * static_cast<double>(i + 1) / static_cast<double>(values.size()));
    s.y.push_back(values[i]);
  }
  s.marker_every = std::max<int>(1, static_cast<int>(values.size() / 12));
  return s;
}

}  // namespace

ExperimentOutput run_monitor_soak(const ExperimentOptions& options, const std::filesystem::path& directory) {
  const std::size_t streams = options.quick ? 2 : 100;
  const int frames_per_stream = options.quick ? 10 : 100;
  const std::size_t seeds_per_bump = options.quick ? 1 : 8;
  const int bump_frames = options.quick ? 3 : 5;  // a confirmation is due within 3
  ProgressTracker progress(options.progress, "monitor", streams + kBumps.size() * seeds_per_bump);

  // False alarms.
  progress.start_stage("still streams with people");
  std::vector<std::vector<MonitorObservation>> still(streams);
  run_cases(streams, options.num_threads, progress, [&](std::size_t i) {
    still[i] = watch("people", "", options.seed * 1000 + i, frames_per_stream);
  });

  // Detection.
  progress.start_stage("camera bumps with people");
  std::vector<BumpRow> bumps(kBumps.size() * seeds_per_bump);
  run_cases(bumps.size(), options.num_threads, progress, [&](std::size_t i) {
    BumpRow& row = bumps[i];
    row.bump = kBumps[i / seeds_per_bump];
    row.seed = options.seed * 1000 + i % seeds_per_bump;
    const std::vector<MonitorObservation> seen = watch("camera-bump", row.bump, row.seed, bump_frames);
    for (std::size_t k = 0; k < seen.size(); ++k) {
      if (seen[k].event && row.confirmed_at == 0) row.confirmed_at = static_cast<int>(k) + 1;
      row.moved_frames += seen[k].moved;
      row.z_scores.push_back(seen[k].z_score);
    }
  });

  ExperimentOutput output;
  output.directory = directory;
  output.cases = streams + bumps.size();

  CsvTable frame_table;
  frame_table.header = {"stream", "seed", "frame", "state", "moved", "event", "translation_mm", "rotation_deg",
                        "z_score", "consistent", "near_miss", "unrelated", "time_ms"};
  std::size_t frames = 0, false_alarms = 0, suspicions = 0, occluded = 0;
  std::vector<double> still_z, times;
  for (std::size_t s = 0; s < streams; ++s) {
    for (const MonitorObservation& o : still[s]) {
      frame_table.add_row({std::to_string(s), std::to_string(options.seed * 1000 + s), std::to_string(o.frame_index),
                           to_string(o.state), std::to_string(o.moved), std::to_string(o.event),
                           csv_number(1e3 * o.translation_m), csv_number(o.rotation_deg), csv_number(o.z_score),
                           std::to_string(o.counts.consistent), std::to_string(o.counts.near_miss),
                           std::to_string(o.counts.unrelated), csv_number(o.time_ms)});
      ++frames;
      false_alarms += o.event;
      suspicions += o.moved;
      occluded += o.state == MonitorState::kOccluded;
      if (o.state != MonitorState::kOccluded) still_z.push_back(o.z_score);
      times.push_back(o.time_ms);
    }
  }
  write_csv(frame_table, directory / "monitor_frames.csv");
  output.files.push_back(directory / "monitor_frames.csv");

  CsvTable bump_table;
  bump_table.header = {"bump", "seed", "confirmed_at_frame", "moved_frames", "frames", "min_z_score"};
  std::vector<double> bumped_z;
  std::size_t within_three = 0;
  for (const BumpRow& b : bumps) {
    bump_table.add_row({b.bump, std::to_string(b.seed), std::to_string(b.confirmed_at), std::to_string(b.moved_frames),
                        std::to_string(bump_frames),
                        csv_number(*std::min_element(b.z_scores.begin(), b.z_scores.end()))});
    within_three += b.confirmed_at >= 1 && b.confirmed_at <= 3;
    bumped_z.insert(bumped_z.end(), b.z_scores.begin(), b.z_scores.end());
  }
  write_csv(bump_table, directory / "monitor_bumps.csv");
  output.files.push_back(directory / "monitor_bumps.csv");

  const double significance = MonitorOptions{}.significance;
  Figure figure;
  figure.title = "Bump monitor on simulated streams with people";
  Panel z;
  z.title = "Motion z-score per frame (sorted)";
  z.x_label = "frames [%]";
  z.y_label = "z-score";
  z.y_scale = Scale::kLog10;
  z.y_floor = 0.1;
  z.series = {distribution("still, people moving (" + std::to_string(still_z.size()) + " frames)", still_z),
              distribution("camera bumps (" + std::to_string(bumped_z.size()) + " frames)", bumped_z)};
  z.reference_lines = {{significance, "significance " + fixed_text(significance, 0)}};
  Panel t;
  t.title = "Time per frame, one thread (sorted)";
  t.x_label = "frames [%]";
  t.y_label = "ms";
  t.series = {distribution("observe()", times)};
  t.reference_lines = {{0.5, "target 0.5 ms"}};
  figure.panels = {z, t};
  plot::write_figure_png(figure, directory / "monitor.png");
  output.files.push_back(directory / "monitor.png");

  std::vector<std::vector<std::string>> bump_rows;
  for (const std::string& bump : kBumps) {
    int confirmed = 0, worst = 0;
    for (const BumpRow& b : bumps) {
      if (b.bump != bump) continue;
      confirmed += b.confirmed_at >= 1 && b.confirmed_at <= 3;
      worst = std::max(worst, b.confirmed_at == 0 ? bump_frames + 1 : b.confirmed_at);
    }
    bump_rows.push_back({"`" + bump + "`", std::to_string(confirmed) + " / " + std::to_string(seeds_per_bump),
                         worst > bump_frames ? "not within " + std::to_string(bump_frames) : std::to_string(worst)});
  }
  std::string md = "# monitor: false alarms and detection of the bump monitor\n\n";
  md += "Simulated Kinect v2 streams of the filled bench (include/recal/sim), " +
        std::string(options.quick ? "quick grid" : "full grid") + ", seed " + std::to_string(options.seed) + ".\n\n";
  md += "## False alarms (camera and bench still, people moving)\n\n";
  md += markdown_table({"frames", "false alarms (confirmed events)", "moved frames (suspicions)", "occluded frames",
                        "z-score median / p99.9 / max"},
                       {{std::to_string(frames), std::to_string(false_alarms), std::to_string(suspicions),
                         std::to_string(occluded),
                         fixed_text(percentile(still_z, 50), 2) + " / " +
                             fixed_text(percentile(still_z, 99.9), 2) + " / " +
                             fixed_text(percentile(still_z, 100), 2)}});
  md += "\nTarget: no false alarm over 10,000 frames. A move needs " + std::to_string(MonitorOptions{}.confirm_frames) +
        " moved frames in a row and a z-score above " + fixed_text(significance, 0) + ".\n\n";
  md += "## Detection (camera bumps, people in view)\n\n";
  md += markdown_table({"bump", "confirmed within 3 frames", "latest confirmation [frame]"}, bump_rows);
  md += "\nTarget: every bump confirmed within 3 frames: " + std::to_string(within_three) + " of " +
        std::to_string(bumps.size()) + ".\n\n";
  md += "## Time per frame (one thread, includes the motion fit)\n\n";
  md += markdown_table({"median [ms]", "p95 [ms]", "max [ms]"},
                       {{fixed_text(percentile(times, 50), 3), fixed_text(percentile(times, 95), 3),
                         fixed_text(percentile(times, 100), 3)}});
  md += "\nTarget: <= 0.5 ms per frame (the benchmark `bench_pipeline --benchmark_filter=Monitor` measures it "
        "without the simulator beside it).\n\n![monitor](monitor.png)\n";
  output.summary = directory / "summary.md";
  write_text_file(output.summary, md);
  output.files.push_back(output.summary);
  return output;
}

}  // namespace recal::experiments
