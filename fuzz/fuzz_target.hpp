#pragma once
// What every recal fuzz target shares: readers take paths, so each input is written to a file in a per-process
// scratch directory (in /dev/shm when it exists: no disk traffic) and the real reader is called on it.
//
// The contract a target checks: a reader either returns or throws recal::Error. Any other exception escaping the
// reader is reported and aborts (libFuzzer saves the input); crashes, leaks and undefined behaviour are caught by
// the sanitizers the targets are built with.
//
// Every target also writes its own seed corpus, from files the project writes itself:
//   fuzz_<name> --write-seeds=DIR
// (libFuzzer ignores flags that start with "--", so the same binary serves both purposes).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace recal::fuzz {

/// The scratch directory of this process, created on first use and removed at exit.
const std::filesystem::path& scratch_dir();

/// Writes `bytes` to scratch_dir()/relative (creating parent folders) and returns the path.
std::filesystem::path write_scratch_file(const std::string& relative, std::string_view bytes);

/// Writes one seed file into `dir`.
void write_seed(const std::filesystem::path& dir, const std::string& name, std::string_view bytes);

/// Calls `body`; a recal::Error is the reader rejecting the input (fine), anything else aborts with its message.
void expect_only_recal_errors(const std::function<void()>& body);

/// Aborts with `what` when `condition` is false: for round-trip properties ("what recal writes reads back").
void check(bool condition, const char* what);

/// The input as a string view.
inline std::string_view as_bytes(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// Installs a log sink that drops messages (readers warn about unknown fields) and handles --write-seeds=DIR by
/// calling `write_seeds(DIR)` and exiting.
void initialize(int* argc, char*** argv, const std::function<void(const std::filesystem::path&)>& write_seeds);

}  // namespace recal::fuzz

/// Defines the libFuzzer entry points of a target from two functions:
///   void write_seeds(const std::filesystem::path& dir);
///   void fuzz_one(std::string_view input);
#define RECAL_FUZZ_TARGET(write_seeds, fuzz_one)                                                   \
  extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {                                    \
    ::recal::fuzz::initialize(argc, argv, write_seeds);                                             \
    return 0;                                                                                       \
  }                                                                                                 \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {               \
    const std::string_view input = ::recal::fuzz::as_bytes(data, size);                             \
    ::recal::fuzz::expect_only_recal_errors([&] { fuzz_one(input); });                             \
    return 0;                                                                                       \
  }
