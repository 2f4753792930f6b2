// FFmpeg is loaded when an Azure Kinect .mkv is first read, never at start: libavformat and what it brings are over
// a hundred shared libraries, most of a one-shot recalibration's process start (issue 19) and of its memory
// (issue 22). Without FFmpeg only that import fails, with a message that names the package to install.
#include <gtest/gtest.h>

#include <string>

#include "cli_expect.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

using testing::run_cli;
using testing::run_shell;
const auto q = testing::quoted;

TEST(CliFfmpegOnDemand, TheCliStartsWithoutFfmpegsLibraries) {
  // The dynamic loader lists every library the executable brings, its dependencies' dependencies included (what
  // ldd prints), and exits without running it.
  const auto r = run_shell("LD_TRACE_LOADED_OBJECTS=1 " + q(testing::cli_path()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_NE(r.out.find("libc.so"), std::string::npos) << "not the loader's list: " << r.out;
  for (const char* library : {"libavformat", "libavcodec", "libavutil", "libswresample"}) {
    EXPECT_EQ(r.out.find(library), std::string::npos) << library << " is loaded at start:\n" << r.out;
  }
}

// Runs the CLI in a private mount namespace where every libavformat.so.* reads as an empty file, as on a machine
// without FFmpeg; skips where this machine allows no such namespace (unprivileged user namespaces turned off).
class WithoutFfmpeg : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::write_file(dir_ / "hide_ffmpeg.sh",
                        "set -e\n"
                        "for f in /usr/lib/*/libavformat.so.* /lib/*/libavformat.so.* /usr/lib/libavformat.so.*; do\n"
                        "  if [ -e \"$f\" ]; then mount --bind /dev/null \"$(readlink -f \"$f\")\"; fi\n"
                        "done\n"
                        "exec \"$@\"\n");
    const auto probe = run_shell(wrapper() + "true");
    if (probe.exit_code != 0) GTEST_SKIP() << "no private mount namespace here: " << probe.err;
  }
  testing::CliResult run(const std::string& arguments) const {
    return run_shell(wrapper() + q(testing::cli_path()) + " " + arguments);
  }
  testing::TempDir dir_;

 private:
  std::string wrapper() const { return "unshare --map-root-user --mount sh " + q(dir_ / "hide_ffmpeg.sh") + " "; }
};

TEST_F(WithoutFfmpeg, EverythingButTheAzureImportWorks) {
  const auto version = run("version");
  EXPECT_EQ(version.exit_code, 0) << version.err;
  EXPECT_NE(version.out.find("recal"), std::string::npos) << version.out;
  const auto simulate = run("simulate --scenario camera-bump --variant x5 --frames 1 --out " + q(dir_ / "cell"));
  EXPECT_EQ(simulate.exit_code, 0) << simulate.err;
}

TEST_F(WithoutFfmpeg, TheAzureImportNamesTheRecordingAndThePackage) {
  // Any .mkv: FFmpeg is needed before the file's contents are looked at.
  testing::write_file(dir_ / "capture.mkv", std::string(4096, '\x1a'));
  const auto r = run("convert " + q(dir_ / "capture.mkv") + " " + q(dir_ / "rec"));
  // A missing library is the environment's failure (exit 1), not bad input.
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_FALSE(r.signaled);
  EXPECT_EQ(r.err.rfind("[recal] " + (dir_ / "capture.mkv").string() + ": ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("reading Azure Kinect recordings needs FFmpeg's libavformat (Debian package libavformat"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("libavformat.so."), std::string::npos) << "the loader's reason: " << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "rec"));
}

}  // namespace
}  // namespace recal
