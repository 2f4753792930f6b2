#pragma once
// One replaceable sink for everything the library wants to say. The library never prints by itself: by default the
// sink discards debug and info and writes warnings to stderr; the CLI and host applications install their own.

#include <functional>
#include <string_view>

namespace recal {

enum class LogLevel { kDebug, kInfo, kWarning };

using LogSink = std::function<void(LogLevel, std::string_view message)>;

/// Replaces the process-wide sink; pass nullptr to restore the default. Thread-safe with respect to log().
void set_log_sink(LogSink sink);

/// Sends a message to the current sink. Thread-safe; concurrent calls are serialised.
void log(LogLevel level, std::string_view message);

}  // namespace recal
