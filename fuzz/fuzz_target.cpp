#include "fuzz_target.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>

#include "recal/core/error.hpp"
#include "recal/core/log.hpp"

namespace recal::fuzz {

namespace fs = std::filesystem;

namespace {

fs::path make_scratch_dir() {
  std::error_code ec;
  const fs::path base = fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm") : fs::temp_directory_path();
  const fs::path dir = base / ("recal-fuzz-" + std::to_string(::getpid()));
  fs::remove_all(dir, ec);
  fs::create_directories(dir);
  return dir;
}

void remove_scratch_dir() {
  std::error_code ec;
  fs::remove_all(scratch_dir(), ec);
}

void write_bytes(const fs::path& file, std::string_view bytes) {
  if (file.has_parent_path()) fs::create_directories(file.parent_path());
  std::ofstream stream(file, std::ios::binary | std::ios::trunc);
  stream.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!stream) {
    std::fprintf(stderr, "recal fuzz: cannot write %s\n", file.c_str());
    std::abort();
  }
}

}  // namespace

const fs::path& scratch_dir() {
  static const fs::path dir = [] {
    fs::path d = make_scratch_dir();
    std::atexit(remove_scratch_dir);
    return d;
  }();
  return dir;
}

fs::path write_scratch_file(const std::string& relative, std::string_view bytes) {
  const fs::path file = scratch_dir() / relative;
  write_bytes(file, bytes);
  return file;
}

void write_seed(const fs::path& dir, const std::string& name, std::string_view bytes) { write_bytes(dir / name, bytes); }

void expect_only_recal_errors(const std::function<void()>& body) {
  try {
    body();
  } catch (const Error&) {
    // The reader rejected the input, as it should for a malformed one.
  } catch (const std::exception& e) {
    std::fprintf(stderr, "recal fuzz: a reader let a non-recal exception escape: %s\n", e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "recal fuzz: a reader let an exception of unknown type escape\n");
    std::abort();
  }
}

void check(bool condition, const char* what) {
  if (condition) return;
  std::fprintf(stderr, "recal fuzz: property violated: %s\n", what);
  std::abort();
}

void initialize(int* argc, char*** argv, const std::function<void(const fs::path&)>& write_seeds) {
  set_log_sink([](LogLevel, std::string_view) {});
  const std::string flag = "--write-seeds=";
  for (int i = 1; i < *argc; ++i) {
    const std::string argument = (*argv)[i];
    if (argument.rfind(flag, 0) != 0) continue;
    const fs::path dir = argument.substr(flag.size());
    fs::create_directories(dir);
    write_seeds(dir);
    std::exit(0);
  }
}

}  // namespace recal::fuzz
