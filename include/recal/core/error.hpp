#pragma once
// recal::Error: the one exception type of the library.
//
// Library code throws Error for misuse and bad input (an unreadable file, a missing field, a NaN in a calibration).
// Data-driven failure (no convergence, too few matches, degenerate geometry) is never an exception: it is a status
// in the result of the call. Every message starts with "[recal]" and names the file and the field when there is one.
// Thread-safety: an immutable value, as std::runtime_error.

#include <stdexcept>
#include <string>

namespace recal {

/// What kind of problem an Error reports; the CLI maps it to an exit code (bad input and usage -> 2, runtime -> 1).
enum class ErrorKind {
  kBadInput,  ///< a file or value given by the user is malformed, missing or inconsistent
  kUsage,     ///< an API or CLI was called with arguments that cannot work together
  kRuntime,   ///< the environment failed: a write failed, a disk is full, a device vanished
};

class Error : public std::runtime_error {
 public:
  /// "[recal] <what>"
  explicit Error(const std::string& what, ErrorKind kind = ErrorKind::kBadInput);
  /// "[recal] <file>: <what>"
  Error(const std::string& file, const std::string& what, ErrorKind kind = ErrorKind::kBadInput);

  ErrorKind kind() const noexcept { return kind_; }
  /// The file named in the message, or empty.
  const std::string& file() const noexcept { return file_; }

 private:
  ErrorKind kind_;
  std::string file_;
};

}  // namespace recal
