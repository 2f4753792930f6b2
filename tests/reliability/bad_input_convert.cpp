// recal convert: damaged datasets of every layout it imports, bad --intrinsics, and outputs it cannot write.
#include "bad_input.hpp"
#include "cli/cli_expect.hpp"
#include "input_fixtures.hpp"
#include "recal/io/calibration_io.hpp"
#include "recal/io/image_io.hpp"
#include "support/test_data.hpp"

namespace recal::testing {
namespace {

namespace fs = std::filesystem;

using DatasetWriter = fs::path (*)(const fs::path&);

/// `recal convert DATASET OUT [extra]` after `damage` changed a valid dataset; the message names `damaged`.
BadInputCase convert_dataset(std::string name, DatasetWriter write, std::string damaged,
                             std::function<void(const fs::path&)> damage, std::string problem,
                             std::string extra = "") {
  return {std::move(name), [=](const fs::path& dir) {
            const fs::path dataset = write(dir / "dataset");
            damage(dataset);
            return CliCall{"convert " + quoted(dataset) + " " + quoted(dir / "out") + extra,
                           (dataset / damaged).string(), problem};
          }};
}

/// `recal convert` of a valid 7-Scenes sequence with --intrinsics FILE holding `bytes`.
BadInputCase convert_intrinsics(std::string name, std::string file_name, std::function<std::string()> bytes,
                                std::string problem) {
  return {std::move(name), [=](const fs::path& dir) {
            const fs::path dataset = write_seven_scenes(dir / "dataset");
            const fs::path file = dir / file_name;
            write_file(file, bytes());
            return CliCall{"convert " + quoted(dataset) + " " + quoted(dir / "out") + " --intrinsics " + quoted(file),
                           file.string(), problem};
          }};
}

void write_text(const fs::path& file, const std::string& text) { write_file(file, text); }

}  // namespace

std::vector<BadInputCase> convert_bad_inputs() {
  return {
      {"convert_missing_input",
       [](const fs::path& dir) {
         return CliCall{"convert " + quoted(dir / "absent") + " " + quoted(dir / "out"), (dir / "absent").string(),
                        "does not exist"};
       }},
      {"convert_unknown_layout",
       [](const fs::path& dir) {
         write_file(dir / "dataset" / "notes.txt", "nothing to import\n");
         return CliCall{"convert " + quoted(dir / "dataset") + " " + quoted(dir / "out"), (dir / "dataset").string(),
                        "cannot tell the dataset layout"};
       }},
      {"convert_output_not_empty",
       [](const fs::path& dir) {
         const fs::path dataset = write_seven_scenes(dir / "dataset");
         write_file(dir / "out" / "keep.txt", "user data\n");
         return CliCall{"convert " + quoted(dataset) + " " + quoted(dir / "out"), (dir / "out").string(),
                        "output already exists and is not an empty directory"};
       }},
      {"convert_unwritable_output",
       [](const fs::path& dir) {
         // A regular file where the output's parent directory should be: no user, root included, can write there.
         const fs::path dataset = write_seven_scenes(dir / "dataset");
         write_file(dir / "blocker", "a file\n");
         return CliCall{"convert " + quoted(dataset) + " " + quoted(dir / "blocker" / "out"),
                        (dir / "blocker").string(), "cannot create", 1};
       }},

      // 7-Scenes.
      convert_dataset("seven_scenes_truncated_depth", write_seven_scenes, "frame-000001.depth.png",
                      [](const fs::path& d) {
                        write_file(d / "frame-000001.depth.png", cut(read_file(d / "frame-000001.depth.png"), 50));
                      },
                      "truncated PNG"),
      convert_dataset("seven_scenes_8bit_depth", write_seven_scenes, "frame-000000.depth.png",
                      [](const fs::path& d) {
                        write_gray_png(d / "frame-000000.depth.png", GrayImage(kFixtureWidth, kFixtureHeight, 3));
                      },
                      "expected a 16-bit single-channel PNG"),
      convert_dataset("seven_scenes_frames_differ_in_size", write_seven_scenes, "frame-000001.depth.png",
                      [](const fs::path& d) { write_png16(d / "frame-000001.depth.png", fixture_depth(8, 8)); },
                      "8x8"),
      convert_dataset("seven_scenes_non_rigid_pose", write_seven_scenes, "frame-000001.pose.txt",
                      [](const fs::path& d) {
                        write_text(d / "frame-000001.pose.txt", "1 0 0 0\n0 3 0 0\n0 0 1 0\n0 0 0 1\n");
                      },
                      "pose is not a rotation"),
      convert_dataset("seven_scenes_nan_pose", write_seven_scenes, "frame-000000.pose.txt",
                      [](const fs::path& d) {
                        write_text(d / "frame-000000.pose.txt", "1 0 0 nan\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
                      },
                      "\"nan\" is not a finite number"),
      convert_dataset("seven_scenes_short_pose", write_seven_scenes, "frame-000000.pose.txt",
                      [](const fs::path& d) { write_text(d / "frame-000000.pose.txt", "1 0 0 0\n0 1 0 0\n"); },
                      "expected a 4x4 matrix (16 numbers), found 8"),
      convert_dataset("seven_scenes_skewed_intrinsics", write_seven_scenes, "camera-intrinsics.txt",
                      [](const fs::path& d) { write_text(d / "camera-intrinsics.txt", "20 1 7.5\n0 20 5.5\n0 0 1\n"); },
                      "no skew"),

      // TUM RGB-D.
      convert_dataset("tum_depth_list_names_missing_file", write_tum, "depth/100.000000.png",
                      [](const fs::path& d) { fs::remove(d / "depth" / "100.000000.png"); }, "does not exist"),
      convert_dataset("tum_infinite_timestamp", write_tum, "depth.txt",
                      [](const fs::path& d) {
                        write_text(d / "depth.txt", "inf depth/100.000000.png\n101.000000 depth/101.000000.png\n");
                      },
                      "\"inf\" is not a finite number"),
      convert_dataset("tum_zero_quaternion", write_tum, "groundtruth.txt",
                      [](const fs::path& d) { write_text(d / "groundtruth.txt", "100.0 0 0 1 0 0 0 0\n"); },
                      "quaternion has norm 0"),
      convert_dataset("tum_colour_size_disagrees", write_tum, "rgb/101.000000.png",
                      [](const fs::path& d) {
                        write_color_png(d / "rgb" / "101.000000.png", ColorImage(8, 8, Rgb8{1, 2, 3}));
                      },
                      "colour image is 8x8 but the depth image is 16x12"),
      convert_dataset("tum_depth_frames_differ_in_size", write_tum, "depth/101.000000.png",
                      [](const fs::path& d) { write_png16(d / "depth" / "101.000000.png", fixture_depth(8, 12)); },
                      "8x12"),

      // Redwood.
      convert_dataset("redwood_non_rigid_trajectory", write_redwood, "trajectory.log",
                      [](const fs::path& d) {
                        write_text(d / "trajectory.log", "0 0 1\n1 0 0 0\n0 1 0 0\n0 0 -1 0\n0 0 0 1\n");
                      },
                      "pose is not a rotation"),
      convert_dataset("redwood_huge_frame_id", write_redwood, "trajectory.log",
                      [](const fs::path& d) {
                        write_text(d / "trajectory.log", "1e300 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
                      },
                      "frame id must be"),
      convert_dataset("redwood_truncated_trajectory", write_redwood, "trajectory.log",
                      [](const fs::path& d) { write_text(d / "trajectory.log", "0 0 1\n1 0 0 0\n0 1 0 0\n"); },
                      "5 lines per frame"),
      convert_dataset("redwood_camera_size_disagrees", write_redwood, "camera_intrinsic.json",
                      [](const fs::path& d) {
                        write_text(d / "camera_intrinsic.json",
                                   R"({"width": 640, "height": 480, "intrinsic_matrix": [20,0,0,0,20,0,7.5,5.5,1]})");
                      },
                      "describes a 640x480 camera but the depth images are 16x12"),

      convert_dataset("redwood_corrupt_jpeg_colour", write_redwood, "color/00001.jpg",
                      [](const fs::path& d) {
                        // Junk before the end-of-image marker: libjpeg decodes it with a warning about corrupt data.
                        const std::string jpeg = read_file(d / "color" / "00000.jpg");
                        write_file(d / "color" / "00001.jpg", cut(jpeg, -2) + std::string(13, '\x42') + "\xff\xd9");
                      },
                      "unreadable JPEG"),

      // Azure Kinect Matroska.
      {"mkv_garbage",
       [](const fs::path& dir) {
         write_file(dir / "take.mkv", std::string(4096, '\x5a'));
         return CliCall{"convert " + quoted(dir / "take.mkv") + " " + quoted(dir / "out"), (dir / "take.mkv").string(),
                        "cannot open as a Matroska recording"};
       }},
      {"mkv_that_is_a_wav_file",
       [](const fs::path& dir) {
         // FFmpeg opens it, as another format (the demuxer once leaked its context on this path).
         auto u32 = [](std::uint32_t v) { return std::string{char(v), char(v >> 8), char(v >> 16), char(v >> 24)}; };
         auto u16 = [](std::uint16_t v) { return std::string{char(v), char(v >> 8)}; };
         const std::string samples(800, '\0');
         const std::string wav = "RIFF" + u32(36 + 800) + "WAVEfmt " + u32(16) + u16(1) + u16(1) + u32(8000) +
                                 u32(16000) + u16(2) + u16(16) + "data" + u32(800) + samples;
         write_file(dir / "take.mkv", wav);
         return CliCall{"convert " + quoted(dir / "take.mkv") + " " + quoted(dir / "out"), (dir / "take.mkv").string(),
                        "not a Matroska file (FFmpeg reads it as wav)"};
       }},
      {"mkv_empty",
       [](const fs::path& dir) {
         write_file(dir / "take.mkv", "");
         return CliCall{"convert " + quoted(dir / "take.mkv") + " " + quoted(dir / "out"), (dir / "take.mkv").string(),
                        "Matroska"};
       }},

      // --intrinsics.
      convert_intrinsics("intrinsics_yaml_garbage", "calib_ir.yaml", [] { return std::string("{{{{ ]]]]\n"); },
                         "YAML"),
      convert_intrinsics("intrinsics_json_with_nan", "calibration.json",
                         [] { return replaced(calibration_text(), "\"fx\": 20.0", "\"fx\": NaN"); }, "not valid JSON"),
      convert_intrinsics("intrinsics_for_another_size", "calib_ir.yaml", [] { return intrinsics_yaml(); },
                         "--intrinsics describe a 512x424 camera"),
      convert_intrinsics("intrinsics_unknown_file_type", "camera.txt", [] { return std::string("20 0 7.5\n"); },
                         "unknown intrinsics file type"),
  };
}

}  // namespace recal::testing
