#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "cli_expect.hpp"
#include "simulated_cell.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::run_cli;

// One simulated 5 cm camera bump with three frames before and three after, for all tests of this file.
const fs::path& bumped_cell() {
  return testing::simulated_cell("--scenario camera-bump --variant x5 --frames 3 --seed 3");
}

// The image `kind` ("depth" or "ir") of stream frame `index`: the reference recording's three frames, then the
// current recording's.
fs::path source_image(int index, const char* kind) {
  const char* recording = index < 3 ? "reference" : "current";
  char name[16];
  std::snprintf(name, sizeof name, "%06d.png", index % 3);
  return bumped_cell() / recording / kind / name;
}

fs::path stream_image(const fs::path& stream, int index, const char* kind) {
  char name[16];
  std::snprintf(name, sizeof name, "%06d.png", index);
  return stream / kind / name;
}

// A writer that ignores the contract: the file is written in place, in `pieces` parts with a pause after each, so
// that a reader can find it half written.
void write_in_pieces(const fs::path& file, const std::string& bytes, int pieces, std::chrono::milliseconds pause) {
  std::ofstream out(file, std::ios::binary);
  const std::size_t step = bytes.size() / static_cast<std::size_t>(pieces) + 1;
  for (std::size_t at = 0; at < bytes.size(); at += step) {
    out.write(bytes.data() + at, static_cast<std::streamsize>(std::min(step, bytes.size() - at)));
    out.flush();
    std::this_thread::sleep_for(pause);
  }
}

std::vector<json> json_lines(const std::string& text) {
  std::vector<json> lines;
  std::istringstream s(text);
  for (std::string line; std::getline(s, line);) lines.push_back(json::parse(line));
  return lines;
}

// The writer race of an integrator's own program: depth PNGs written in place in pieces, the IR image after its
// depth, and the last frame cut short for good. The monitor waits for each frame, skips the one that never
// completes with a warning, detects the bump, and ends by its idle timeout with exit 0. The stream has no
// calibration.json: the reference's is used.
TEST(CliMonitor, FollowWaitsForFramesCaughtHalfWrittenAndSkipsOneThatNeverCompletes) {
  const fs::path& cell = bumped_cell();
  testing::TempDir dir;
  const fs::path stream = dir / "stream";
  fs::create_directories(stream / "depth");
  fs::create_directories(stream / "ir");
  // Frame 0 is there before the monitor starts; the others are written while it reads.
  fs::copy_file(source_image(0, "ir"), stream_image(stream, 0, "ir"));
  fs::copy_file(source_image(0, "depth"), stream_image(stream, 0, "depth"));
  testing::CliProcess monitor({"monitor", "--reference", (cell / "reference").string(), "--stream", stream.string(),
                               "--follow", "--poll-ms", "20", "--incomplete-polls", "50", "--idle-timeout", "2",
                               "--json"});
  for (int wait = 0; wait < 6000 && monitor.out_so_far().find("\"frame\":0") == std::string::npos; ++wait) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_NE(monitor.out_so_far().find("\"frame\":0"), std::string::npos) << "the monitor did not start";
  const auto pause = std::chrono::milliseconds(30);
  for (int index = 1; index <= 4; ++index) {
    write_in_pieces(stream_image(stream, index, "depth"), testing::read_file(source_image(index, "depth")), 3, pause);
    std::this_thread::sleep_for(pause);
    write_in_pieces(stream_image(stream, index, "ir"), testing::read_file(source_image(index, "ir")), 3, pause);
    std::this_thread::sleep_for(2 * pause);
  }
  const std::string cut = testing::read_file(source_image(5, "depth"));
  testing::write_file(stream_image(stream, 5, "depth"), cut.substr(0, cut.size() / 2));

  const testing::CliResult r = monitor.finish();
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  std::set<int> observed;
  bool move_confirmed = false;
  std::vector<int> skipped;
  for (const json& line : json_lines(r.out)) {
    if (line.contains("reference_model")) continue;  // where the model came from, before the frames
    if (line.contains("skipped")) {
      skipped.push_back(line["frame"].get<int>());
      continue;
    }
    observed.insert(line["frame"].get<int>());
    move_confirmed = move_confirmed || line["event"].get<bool>();
  }
  EXPECT_EQ(observed, (std::set<int>{0, 1, 2, 3, 4})) << r.out;
  EXPECT_TRUE(move_confirmed) << r.out;
  EXPECT_EQ(skipped, std::vector<int>{5}) << r.out;
  // One warning, naming the file and why.
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("[recal] warning: " + stream_image(stream, 5, "depth").string() + ": truncated PNG"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("frame 5 skipped, still incomplete after 50 poll intervals"), std::string::npos) << r.err;
}

// The monitor recalibrates on the settled frame after the bump; the calibration cannot be written, so it prints the
// verdict and the pose, names the problem on stderr, stops, and exits 3.
TEST(CliMonitor, ACalibrationThatCannotBeWrittenIsPrintedFirstAndStopsWithExitThree) {
  testing::TempDir dir;
  ASSERT_EQ(run_cli("simulate --scenario camera-bump --variant x5 --frames 4 --seed 3 --sequence --out " +
                    testing::quoted(dir / "sequence"))
                .exit_code,
            0);
  testing::write_file(dir / "blocker", "a file\n");
  const std::string sequence = testing::quoted(dir / "sequence");
  const auto r = run_cli("monitor --reference " + sequence + " --reference-frames 4 --stream " + sequence +
                         " --recalibrate --out " + testing::quoted(dir / "blocker" / "calibration.json"));
  EXPECT_EQ(r.exit_code, 3) << r.err << r.out;
  EXPECT_NE(r.out.find(": recalibration ACCEPTED: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("    translation (0.050"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("NOT WRITTEN to " + (dir / "blocker" / "calibration.json").string()), std::string::npos)
      << r.out;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find((dir / "blocker").string()), std::string::npos) << r.err;
}

TEST(CliMonitor, HelpStatesTheWriterContractAndTheExitCodes) {
  const auto help = run_cli("monitor --help");
  ASSERT_EQ(help.exit_code, 0);
  for (const char* text : {"rename it into place, the IR image before the depth image", "--incomplete-polls",
                           "without one, the reference's is used", "3 a recalibration was accepted"}) {
    EXPECT_NE(help.out.find(text), std::string::npos) << text << "\n" << help.out;
  }
}

}  // namespace
}  // namespace recal
