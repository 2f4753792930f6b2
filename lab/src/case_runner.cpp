#include "case_runner.hpp"

#include <exception>
#include <utility>

namespace recal::experiments {

ProgressTracker::ProgressTracker(ProgressCallback callback, std::string experiment, std::size_t total_cases)
    : callback_(std::move(callback)), experiment_(std::move(experiment)), total_(total_cases) {}

void ProgressTracker::start_stage(const std::string& stage) {
  std::lock_guard<std::mutex> lock(mutex_);
  stage_ = stage;
  if (callback_) callback_(ProgressUpdate{experiment_, stage_, done_, total_, true});
}

void ProgressTracker::case_done() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++done_;
  if (callback_) callback_(ProgressUpdate{experiment_, stage_, done_, total_, false});
}

void run_cases(std::size_t count, int num_threads, ProgressTracker& progress,
               const std::function<void(std::size_t)>& body) {
  std::exception_ptr failure;
  std::mutex failure_mutex;
  const long n = static_cast<long>(count);
#pragma omp parallel for schedule(dynamic, 1) num_threads(num_threads > 0 ? num_threads : 1)
  for (long i = 0; i < n; ++i) {
    {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (failure) continue;
    }
    try {
      body(static_cast<std::size_t>(i));
      progress.case_done();
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);
}

}  // namespace recal::experiments
