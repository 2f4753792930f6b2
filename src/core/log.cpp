#include "recal/core/log.hpp"

#include <iostream>
#include <mutex>

namespace recal {
namespace {

std::mutex& sink_mutex() {
  static std::mutex mutex;
  return mutex;
}

LogSink& current_sink() {
  static LogSink sink;
  return sink;
}

}  // namespace

void set_log_sink(LogSink sink) {
  std::lock_guard<std::mutex> lock(sink_mutex());
  current_sink() = std::move(sink);
}

void log(LogLevel level, std::string_view message) {
  std::lock_guard<std::mutex> lock(sink_mutex());
  if (current_sink()) {
    current_sink()(level, message);
  } else if (level == LogLevel::kWarning) {
    std::cerr << "[recal] warning: " << message << '\n';
  }
}

}  // namespace recal
