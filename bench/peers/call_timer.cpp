#include <chrono>
#include <ctime>

#include "peer_method.hpp"

namespace recal::peers {
namespace {

double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double wall_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

CallTimer::CallTimer() : cpu_start_s_(process_cpu_s()), wall_start_s_(wall_s()) {}

void CallTimer::stop(PeerRun& run) const {
  run.cpu_ms = 1e3 * (process_cpu_s() - cpu_start_s_);
  run.wall_ms = 1e3 * (wall_s() - wall_start_s_);
}

}  // namespace recal::peers
