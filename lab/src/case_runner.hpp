#pragma once
// Shared machinery of the experiments: progress accounting and running independent cases on several threads.

#include <cstddef>
#include <functional>
#include <mutex>
#include <string>

#include "recal/lab/experiment.hpp"

namespace recal::experiments {

/// Counts finished cases and forwards progress to the options' callback, one call at a time.
class ProgressTracker {
 public:
  ProgressTracker(ProgressCallback callback, std::string experiment, std::size_t total_cases);
  /// Announces the next stage (the cases that follow belong to it).
  void start_stage(const std::string& stage);
  /// One case finished. Thread-safe.
  void case_done();

 private:
  ProgressCallback callback_;
  std::string experiment_;
  std::string stage_;
  std::size_t total_ = 0;
  std::size_t done_ = 0;
  std::mutex mutex_;
};

/// Calls body(i) for i in [0, count) on up to num_threads threads (dynamic schedule), reporting each finished case
/// to `progress`. The body must write its result to slot i only. The first exception a body throws is rethrown
/// after all threads stopped.
void run_cases(std::size_t count, int num_threads, ProgressTracker& progress,
               const std::function<void(std::size_t)>& body);

}  // namespace recal::experiments
