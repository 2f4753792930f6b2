// recal info: damaged files of every format it reads, and damaged recordings.
#include <cmath>
#include <limits>

#include "bad_input.hpp"
#include "cli/cli_expect.hpp"
#include "input_fixtures.hpp"
#include "recal/io/image_io.hpp"
#include "recal/io/point_cloud_io.hpp"
#include "support/test_data.hpp"

namespace recal::testing {
namespace {

namespace fs = std::filesystem;

/// `recal info FILE` where FILE holds `bytes`.
BadInputCase info_file(std::string name, std::string file_name, std::function<std::string()> bytes,
                       std::string problem) {
  return {std::move(name), [=](const fs::path& dir) {
            const fs::path file = dir / file_name;
            write_file(file, bytes());
            return CliCall{"info " + quoted(file), file.string(), problem};
          }};
}

/// `recal info RECORDING` after `damage` changed one file of a valid recording; the message names `damaged`.
BadInputCase info_recording(std::string name, std::string damaged, std::function<void(const fs::path&)> damage,
                            std::string problem) {
  return {std::move(name), [=](const fs::path& dir) {
            const fs::path recording = write_fixture_recording(dir / "rec");
            damage(recording);
            return CliCall{"info " + quoted(recording), (damaged.empty() ? recording : recording / damaged).string(),
                           problem};
          }};
}

std::string calibration_with(const std::string& from, const std::string& to) {
  return replaced(calibration_text(), from, to);
}

// The fixture's pose is written by pretty_json: the first row of T_world_camera starts with this entry.
std::string first_pose_entry() {
  const std::string text = calibration_text();
  const std::size_t row = text.find("[", text.find("\"T_world_camera\"") + 20);
  return text.substr(row + 1, text.find(',', row) - row - 1);
}

std::string pcd_header(const std::string& fields_block, const std::string& data) {
  return "VERSION 0.7\n" + fields_block + "\nVIEWPOINT 0 0 0 1 0 0 0\nDATA ascii\n" + data;
}

std::string ply_ascii(const std::string& header_lines, const std::string& data) {
  return "ply\nformat ascii 1.0\n" + header_lines + "end_header\n" + data;
}

// CRC-32 of the PNG specification over a chunk's type and data, to forge chunks that pass the structural checks.
std::uint32_t png_crc(const std::string& bytes) {
  std::uint32_t crc = 0xffffffffu;
  for (unsigned char b : bytes) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) crc = (crc & 1u) ? 0xedb88320u ^ (crc >> 1) : crc >> 1;
  }
  return crc ^ 0xffffffffu;
}

void put_u32(std::string& bytes, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) bytes[at + static_cast<std::size_t>(i)] = static_cast<char>(v >> (24 - 8 * i));
}

/// A valid 16-bit PNG whose IHDR claims `width` x `height` pixels (CRC fixed up).
std::string png_claiming(std::uint32_t width, std::uint32_t height) {
  std::string b = png16_bytes();
  put_u32(b, 16, width);  // IHDR data starts after the signature (8), the length (4) and the type (4)
  put_u32(b, 20, height);
  put_u32(b, 29, png_crc(b.substr(12, 17)));
  return b;
}

std::string garbage(std::size_t n) {
  std::string bytes(n, '\0');
  unsigned state = 12345;
  for (char& c : bytes) {
    state = state * 1103515245u + 12345u;
    c = static_cast<char>(state >> 16);
  }
  return bytes;
}

}  // namespace

std::vector<BadInputCase> info_bad_inputs() {
  const std::string xyz_header = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2";
  return {
      // Missing and misplaced paths.
      {"missing_path",
       [](const fs::path& dir) {
         return CliCall{"info " + quoted(dir / "absent.pcd"), (dir / "absent.pcd").string(), "does not exist"};
       }},
      {"directory_without_calibration",
       [](const fs::path& dir) {
         fs::create_directories(dir / "empty");
         return CliCall{"info " + quoted(dir / "empty"), (dir / "empty").string(), "not a recording"};
       }},
      info_file("unknown_extension", "points.xyz", [] { return std::string("1 2 3\n"); }, "recal info reads"),

      // PCD.
      info_file("pcd_empty_file", "empty.pcd", [] { return std::string(); }, "empty file"),
      info_file("pcd_garbage", "garbage.pcd", [] { return garbage(3000); }, "not a PCD file"),
      info_file("pcd_truncated_header", "header.pcd", [] { return cut(pcd_bytes(), 40); }, "no DATA line"),
      info_file("pcd_truncated_binary", "cut.pcd", [] { return cut(pcd_bytes(), -7); }, "(truncated file?)"),
      info_file("pcd_truncated_compressed", "cut_lzf.pcd",
                [] { return cut(format_pcd(fixture_cloud(), PcdEncoding::kBinaryCompressed), -5); },
                "binary_compressed data is truncated"),
      info_file("pcd_corrupt_compressed", "corrupt_lzf.pcd",
                [] {
                  std::string b = format_pcd(fixture_cloud(), PcdEncoding::kBinaryCompressed);
                  const std::size_t data = b.find("DATA binary_compressed\n") + 23 + 8;
                  b[data] = static_cast<char>(0xe0);  // a back reference before the start of the output
                  b[data + 1] = static_cast<char>(0xff);
                  return b;
                },
                "corrupt LZF data"),
      info_file("pcd_points_disagree_with_width_height", "lying.pcd",
                [=] { return pcd_header(replaced(xyz_header, "POINTS 2", "POINTS 3"), "1 2 3\n4 5 6\n"); },
                "POINTS 3 != WIDTH x HEIGHT"),
      info_file("pcd_sizes_disagree_with_fields", "sizes.pcd",
                [=] { return pcd_header(replaced(xyz_header, "SIZE 4 4 4", "SIZE 4 4"), "1 2 3\n4 5 6\n"); },
                "SIZE has 2 values but FIELDS names 3"),
      info_file("pcd_wrong_bit_depth", "bits.pcd",
                [=] { return pcd_header(replaced(xyz_header, "SIZE 4 4 4", "SIZE 4 4 2"), "1 2 3\n4 5 6\n"); },
                "which recal cannot read"),
      info_file("pcd_no_xyz", "noxyz.pcd",
                [] {
                  return pcd_header("FIELDS a b\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1", "1 2\n");
                },
                "no x y z fields"),
      info_file("pcd_nan_viewpoint", "viewpoint.pcd",
                [=] {
                  return replaced(pcd_header(xyz_header, "1 2 3\n4 5 6\n"), "VIEWPOINT 0 0 0 1", "VIEWPOINT 0 nan 0 1");
                },
                "VIEWPOINT value \"nan\" is not a finite number"),
      info_file("pcd_value_not_a_number", "text.pcd", [=] { return pcd_header(xyz_header, "1 2 3\n4 five 6\n"); },
                "\"five\" is not a valid F4 value"),
      info_file("pcd_more_points_than_declared", "long.pcd",
                [=] { return pcd_header(xyz_header, "1 2 3\n4 5 6\n7 8 9\n"); }, "more than the 2 points"),

      // PLY.
      info_file("ply_garbage", "garbage.ply", [] { return garbage(2000); }, "not a PLY file"),
      info_file("ply_truncated_binary", "cut.ply", [] { return cut(ply_bytes(), -3); }, "PLY data is truncated"),
      info_file("ply_truncated_header", "header.ply",
                [] { return cut(ply_bytes(), static_cast<long>(ply_bytes().find("end_header"))); },
                "no end_header line"),
      info_file("ply_vertex_count_larger_than_file", "count.ply",
                [] { return replaced(ply_bytes(), "element vertex 20", "element vertex 2000000000"); },
                "more than the file can hold"),
      info_file("ply_no_vertex_element", "faces.ply",
                [] { return ply_ascii("element face 1\nproperty list uchar int vertex_indices\n", "3 0 1 2\n"); },
                "no vertex element"),
      info_file("ply_list_as_coordinate", "list.ply",
                [] {
                  return ply_ascii("element vertex 1\nproperty list uchar float x\nproperty float y\nproperty float z\n",
                                   "1 0 0 0\n");
                },
                "must not be a list"),
      info_file("ply_two_vertex_elements", "twice.ply",
                [] {
                  return ply_ascii("element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                                   "element vertex 1\nproperty float z\n",
                                   "1 2 3\n4\n");
                },
                "a second vertex element"),
      info_file("ply_data_after_last_element", "extra.ply", [] { return ply_bytes() + "trailing"; },
                "PLY data continues after"),

      // PNG.
      info_file("png_garbage", "garbage.png", [] { return garbage(500); }, "not a PNG file"),
      info_file("png_truncated", "cut.png", [] { return cut(png16_bytes(), -20); }, "truncated PNG"),
      info_file("png_crc_mismatch", "crc.png",
                [] {
                  std::string b = png16_bytes();
                  b[20] = static_cast<char>(b[20] ^ 1);  // inside IHDR's data
                  return b;
                },
                "CRC mismatch"),

      info_file("png_decompression_bomb", "huge.png", [] { return png_claiming(100000, 100000); },
                "larger than recal reads"),

      // calibration.json.
      info_file("calibration_not_json", "calibration.json", [] { return std::string("camera: 512x424\n"); },
                "not valid JSON"),
      info_file("calibration_truncated", "calibration.json", [] { return cut(calibration_text(), -40); },
                "not valid JSON"),
      info_file("calibration_nan_literal", "calibration.json",
                [] { return calibration_with("\"fx\": 20.0", "\"fx\": NaN"); }, "NaN, Infinity"),
      info_file("calibration_null_for_number", "calibration.json",
                [] { return calibration_with("\"fx\": 20.0", "\"fx\": null"); }, "camera.fx must be a number"),
      info_file("calibration_infinite_number", "calibration.json",
                [] { return calibration_with("\"fy\": 20.0", "\"fy\": 1e400"); },
                "number overflow parsing '1e400'"),
      info_file("calibration_negative_focal_length", "calibration.json",
                [] { return calibration_with("\"fx\": 20.0", "\"fx\": -20.0"); }, "camera.fx must be positive"),
      info_file("calibration_zero_width", "calibration.json",
                [] { return calibration_with("\"width\": 16", "\"width\": 0"); }, "camera.width must be in [1,"),
      info_file("calibration_non_rigid_pose", "calibration.json",
                [] { return calibration_with(first_pose_entry(), "2.5"); }, "T_world_camera is not a rigid transform"),
      info_file("calibration_pose_with_wrong_shape", "calibration.json",
                [] { return calibration_with("\"T_world_camera\": [", "\"T_world_camera\": [[0, 0, 0, 1], "); },
                "T_world_camera must be a 4x4 matrix"),
      info_file("calibration_zero_depth_scale", "calibration.json",
                [] { return calibration_with("\"depth_scale_m\": 0.001", "\"depth_scale_m\": 0"); },
                "depth_scale_m must be positive"),
      info_file("calibration_invalid_code_out_of_range", "calibration.json",
                [] { return calibration_with("[0, 65535]", "[0, 70000]"); }, "invalid_depth_values[1] must be in"),
      info_file("calibration_inverted_workspace", "calibration.json",
                [] { return calibration_with("\"max\": [0.5, 0.5, 0.4]", "\"max\": [0.5, -0.9, 0.4]"); },
                "workspace_world must have finite min <= max"),
      info_file("calibration_misspelt_camera", "calibration.json",
                [] { return calibration_with("\"camera\"", "\"kamera\""); },
                "unknown field kamera (did you mean camera?)"),
      info_file("calibration_misspelt_workspace", "calibration.json",
                [] { return calibration_with("\"workspace_world\"", "\"worksapce_world\""); },
                "unknown field worksapce_world (did you mean workspace_world?)"),
      info_file("calibration_unknown_field", "calibration.json",
                [] { return calibration_with("\"format\"", "\"notes\": \"bench 3\", \"format\""); },
                "unknown field notes (known fields: format, camera"),
      info_file("calibration_unknown_format", "calibration.json",
                [] { return calibration_with("recal-calibration/1", "recal-calibration/9"); }, "unknown format"),
      info_file("calibration_deeply_nested", "calibration.json",
                [] { return std::string(200000, '[') + std::string(200000, ']'); },
                "JSON nested more than 64 levels deep"),

      // ground_truth.json.
      info_file("ground_truth_truncated", "ground_truth.json",
                [] { return std::string(R"({"format": "recal-ground-truth/1", "frames": [{"index": 0, )"); },
                "not valid JSON"),
      info_file("ground_truth_repeated_frame", "ground_truth.json",
                [] {
                  const std::string pose = "[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]";
                  return R"({"format": "recal-ground-truth/1", "frames": [{"index": 3, "T_world_camera": )" + pose +
                         R"(}, {"index": 3, "T_world_camera": )" + pose + "}]}";
                },
                "frames[1].index repeats frame 3"),
      info_file("ground_truth_non_rigid_pose", "ground_truth.json",
                [] {
                  return std::string(R"({"format": "recal-ground-truth/1", "frames": [{"index": 0, "T_world_camera": )"
                                     R"([[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]})");
                },
                "frames[0].T_world_camera is not a rigid transform"),
      info_file("ground_truth_infinite_translation", "ground_truth.json",
                [] {
                  return std::string(R"({"format": "recal-ground-truth/1", "frames": [{"index": 0, "T_world_camera": )"
                                     R"([[1,0,0,1e999],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]})");
                },
                "number overflow parsing '1e999'"),
      info_file("ground_truth_deeply_nested_scenario", "ground_truth.json",
                [] {
                  return R"({"format": "recal-ground-truth/1", "frames": [], "scenario": {"a": )" +
                         std::string(300000, '[') + std::string(300000, ']') + "}}";
                },
                "JSON nested more than 64 levels deep"),

      // iai_kinect2 YAML.
      info_file("yaml_garbage", "calib_ir.yaml", [] { return garbage(700); }, "YAML"),
      info_file("yaml_truncated", "calib_ir.yaml", [] { return cut(intrinsics_yaml(), -60); }, "calib_ir.yaml"),
      info_file("yaml_missing_camera_matrix", "calib_ir.yaml",
                [] { return replaced(intrinsics_yaml(), "cameraMatrix", "cameraMatrx"); }, "missing field cameraMatrix"),
      info_file("yaml_matrix_size_beyond_memory", "calib_ir.yaml",
                [] { return replaced(intrinsics_yaml(), "rows: 3", "rows: 1000000000"); },
                "cameraMatrix declares a 1000000000x3 matrix"),
      info_file("yaml_key_that_breaks_the_parser", "calib_ir.yaml",
                [] {
                  // Found by fuzz_intrinsics_yaml: OpenCV's parser throws std::length_error on this key.
                  return std::string("%YAML:1.0\n---\ncameraMatrix: !!opencv-matrix\n   rows: 6\n   cols: 3\n   dt: f\n"
                                     "   : [ 3.66899994e+02, 0., , 0., 1. ]\n");
                },
                "not a valid OpenCV FileStorage YAML file"),
      info_file("yaml_second_document", "calib_ir.yaml",
                // Found by fuzz_intrinsics_yaml: OpenCV's parser loops forever on this one.
                [] { return std::string("%YAML:1.0\n---\nao: 1\n---- a,\n pe\n"); },
                "line 4: holds more than one YAML document"),
      info_file("yaml_junk_line_ending_the_map", "calib_ir.yaml",
                // Found by fuzz_intrinsics_yaml: OpenCV's parser loops forever after a top-level map ends early.
                [] { return std::string("%YAML:1.0\n---- ao\n---- a,\n pe\n"); }, "line 2: text after ---"),
      info_file("yaml_not_ascii", "calib_ir.yaml",
                // Found by fuzz_intrinsics_yaml (a hang too): the non-ASCII line ends the top-level map early.
                [] { return std::string("%YAML:1.0\ncameraMatrix: !!opencv-matrix\n   rows: 6\n\xf5\xd2\xd2-\n"); },
                "byte 51 is not printable ASCII"),
      info_file("yaml_nan_focal_length", "calib_ir.yaml",
                [] { return replaced(intrinsics_yaml(), "3.6689999999999998e+02", ".nan"); },
                "camera matrix has a NaN or infinite entry"),
      info_file("yaml_wrong_distortion_count", "calib_ir.yaml",
                [] {
                  return replaced(replaced(intrinsics_yaml(), "cols: 5", "cols: 3"),
                                  "1.6000000000000001e-04, -5.1000000000000004e-04,\n       1.0500000000000000e-01 ]",
                                  "1.6e-04 ]");
                },
                "distortionCoefficients must hold 4, 5 or 8 values"),

      // Recordings.
      info_recording("recording_without_depth_folder", "",
                     [](const fs::path& rec) { fs::remove_all(rec / "depth"); }, "the depth/ folder is missing"),
      info_recording("recording_truncated_depth_png", "depth/000001.png",
                     [](const fs::path& rec) {
                       write_file(rec / "depth/000001.png", cut(read_file(rec / "depth/000001.png"), -30));
                     },
                     "truncated PNG"),
      info_recording("recording_8bit_depth", "depth/000001.png",
                     [](const fs::path& rec) {
                       write_gray_png(rec / "depth/000001.png", GrayImage(kFixtureWidth, kFixtureHeight, 9));
                     },
                     "expected a 16-bit single-channel PNG for depth"),
      info_recording("recording_depth_size_disagrees_with_calibration", "depth/000000.png",
                     [](const fs::path& rec) { write_png16(rec / "depth/000000.png", fixture_depth(12, 16)); },
                     "image is 12x16 but calibration.json's camera is 16x12"),
      info_recording("recording_ir_size_disagrees_with_depth", "ir/000001.png",
                     [](const fs::path& rec) { write_png16(rec / "ir/000001.png", fixture_depth(8, 12)); },
                     "image is 8x12 but its depth image is 16x12"),
      info_recording("recording_two_files_name_one_frame", "depth",
                     [](const fs::path& rec) { fs::copy_file(rec / "depth/000001.png", rec / "depth/1.png"); },
                     "two files name frame 1"),
      info_recording("recording_nan_in_calibration", "calibration.json",
                     [](const fs::path& rec) {
                       write_file(rec / "calibration.json", calibration_with("\"cx\": 7.5", "\"cx\": NaN"));
                     },
                     "not valid JSON"),
      info_recording("recording_garbage_timestamps", "timestamps.csv",
                     [](const fs::path& rec) { write_file(rec / "timestamps.csv", "index,timestamp_s\n0;1.5\n"); },
                     "line 2 is not \"index,timestamp_s\""),
      info_recording("recording_non_rigid_ground_truth", "ground_truth.json",
                     [](const fs::path& rec) {
                       write_file(rec / "ground_truth.json",
                                  R"({"format": "recal-ground-truth/1", "frames": [{"index": 0, "T_world_camera": )"
                                  R"([[1,0.5,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]})");
                     },
                     "is not a rigid transform"),
  };
}

}  // namespace recal::testing
