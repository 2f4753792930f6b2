#pragma once
// The markdown summary of bunny-sweep: how far each method stays correct per test, beside the study's findings.

#include <cstdint>
#include <string>
#include <vector>

#include "recal/lab/bunny_sweep.hpp"
#include "recal/lab/csv.hpp"

namespace recal::experiments {

/// One method along one sweep.
struct MethodSweep {
  std::string method;
  std::vector<bool> correct;    ///< per swept value
  std::vector<double> mse_m2;   ///< per swept value
  std::vector<double> time_ms;  ///< per swept value
};

/// One test (and axis) of the sweep.
struct SweepSummary {
  std::string title;
  SweepTest test;
  bool primary = true;  ///< false: the robustness repeat about the second axis
  std::string axis;     ///< rotation axis ("z", "y") or "-" for translation tests
  std::string unit;     ///< "m" or "deg"
  std::vector<double> values;
  std::vector<MethodSweep> methods;
  std::string plot_file;  ///< relative to the summary
};

struct SweepSummaryContext {
  bool quick = false;
  int num_threads = 1;
  std::uint64_t seed = 1;
  CorrectnessThresholds correctness;
  std::size_t num_points = 0;
};

/// One row per test, axis and method: cases, correct, how far from 0 they are all correct, the longest correct
/// run, the median MSE of the correct cases and the median time (empty fields where there is no such value).
CsvTable bunny_sweep_summary_csv(const std::vector<SweepSummary>& sweeps);

std::string bunny_sweep_markdown(const std::vector<SweepSummary>& sweeps, const SweepSummaryContext& context);

}  // namespace recal::experiments
