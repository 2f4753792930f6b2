// Writes the frame pairs of bench_pipeline's growth benchmarks as recordings, so that one `recal recalibrate`
// process per size can be timed and its peak memory read (/usr/bin/time -v), as docs/PIPELINE.md does:
//
//   bench_scaled_recordings OUT 512x424 640x576 1280x1152 ...
//
// gives OUT/<W>x<H>/reference and OUT/<W>x<H>/current (with ground_truth.json: the bumped camera's pose, the
// reference camera at the identity). Exit status 2 for bad arguments, 77 when the shared data is missing.
#include <cstdio>
#include <exception>
#include <string>

#include "recal/io/recording.hpp"
#include "scaled_frame.hpp"

int main(int argc, char** argv) {
  using namespace recal;
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s OUT WIDTHxHEIGHT...\n", argv[0]);
    return 2;
  }
  try {
    const std::optional<bench::AzureFrame> azure = bench::read_azure_frame();
    if (!azure) {
      std::fprintf(stderr, "azure_kinect_pyk4a_recording not found (set RECAL_SHARED_DATA)\n");
      return 77;
    }
    const std::filesystem::path out = argv[1];
    for (int a = 2; a < argc; ++a) {
      int width = 0, height = 0;
      if (std::sscanf(argv[a], "%dx%d", &width, &height) != 2 || width < 16 || height < 16) {
        std::fprintf(stderr, "bad size '%s' (WIDTHxHEIGHT)\n", argv[a]);
        return 2;
      }
      const bench::ScaledPair pair = bench::scaled_pair(*azure, width, height);
      const std::filesystem::path dir = out / argv[a];
      RecordingWriter(dir / "reference", pair.reference.calibration).write_frame(pair.reference.frame);
      RecordingWriter current(dir / "current", pair.reference.calibration);
      current.write_frame(pair.current);
      GroundTruth truth;
      FrameTruth bumped;
      bumped.index = pair.current.index;
      bumped.T_world_camera = pair.T_reference_current;
      truth.frames.push_back(bumped);
      current.write_ground_truth(truth);
      std::printf("%s\n", dir.string().c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
