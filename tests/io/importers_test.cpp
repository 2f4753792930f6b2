#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/io/image_io.hpp"
#include "recal/io/importers.hpp"
#include "recal/io/recording.hpp"
#include "error_message.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using testing::error_of;

std::uint16_t median_valid(const DepthImage& depth) {
  std::vector<std::uint16_t> v;
  for (std::uint16_t d : depth.pixels) {
    if (d != 0 && d != 65535) v.push_back(d);
  }
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

std::size_t count_nonzero(const DepthImage& depth) {
  return static_cast<std::size_t>(std::count_if(depth.pixels.begin(), depth.pixels.end(), [](std::uint16_t d) {
    return d != 0;
  }));
}

double motion_deg(const GroundTruth& gt, int a, int b) {
  return rad_to_deg(rotation_distance_rad(gt.find(a)->T_world_camera, gt.find(b)->T_world_camera));
}

double motion_mm(const GroundTruth& gt, int a, int b) {
  return 1000 * translation_distance_m(gt.find(a)->T_world_camera, gt.find(b)->T_world_camera);
}

// ---- real datasets (expected values from each folder's SOURCE.md) ----------------------------------------------

TEST(ImportTumPair, Case1) {
  RECAL_SHARED_DATA_OR_SKIP(input, "tum_fr1_xyz_dvo_pairs/case_1");
  testing::TempDir dir;
  EXPECT_EQ(detect_dataset_format(input), DatasetFormat::kTumPair);
  const ImportResult r = import_dataset(input, dir / "rec");
  EXPECT_EQ(r.format, DatasetFormat::kTumPair);
  EXPECT_EQ(r.frames, 2u);
  EXPECT_EQ(r.frames_with_ground_truth, 2u);
  EXPECT_TRUE(r.has_color);
  const RecordingReader rec(dir / "rec");
  EXPECT_EQ(rec.calibration().depth_scale_m, 1.0 / 5000);
  EXPECT_EQ(rec.calibration().camera.fx, 525.0);
  EXPECT_EQ(rec.calibration().camera.cy, 239.5);
  const Frame prev = rec.read_frame(0);
  EXPECT_EQ(count_nonzero(prev.depth), 232510u);
  EXPECT_EQ(median_valid(prev.depth), 5700);
  ASSERT_TRUE(prev.color);
  const GroundTruth gt = *rec.ground_truth();
  EXPECT_NEAR(motion_deg(gt, 0, 1), 1.38, 0.01);
  EXPECT_NEAR(motion_mm(gt, 0, 1), 21.6, 0.1);
  EXPECT_EQ(gt.find(0)->T_world_camera.translation(), Eigen::Vector3d(1.3303, 0.6256, 1.6464));
  EXPECT_EQ(rec.calibration().T_world_camera.matrix(), gt.find(0)->T_world_camera.matrix());
}

TEST(ImportTumPair, Case2SharesItsCurrentDepthWithCase1) {
  // SOURCE.md's caveat: the two cases' dep_curr.png are the same file, so case_2's pair is inconsistent.
  RECAL_SHARED_DATA_OR_SKIP(root, "tum_fr1_xyz_dvo_pairs");
  testing::TempDir dir;
  import_dataset(root / "case_1", dir / "one");
  const ImportResult two = import_dataset(root / "case_2", dir / "two");
  EXPECT_EQ(two.frames, 2u);
  EXPECT_EQ(RecordingReader(dir / "one").read_frame(1).depth.pixels,
            RecordingReader(dir / "two").read_frame(1).depth.pixels);
  EXPECT_NEAR(motion_mm(*RecordingReader(dir / "two").ground_truth(), 0, 1), 52.1, 0.1);
}

TEST(ImportSevenScenes, SampleWithRepairedPoses) {
  RECAL_SHARED_DATA_OR_SKIP(input, "7scenes_tsdf_fusion_sample");
  testing::TempDir dir;
  EXPECT_EQ(detect_dataset_format(input), DatasetFormat::kSevenScenes);
  const ImportResult r = import_dataset(input, dir / "rec");
  EXPECT_EQ(r.frames, 25u);
  EXPECT_EQ(r.frames_with_ground_truth, 25u);
  EXPECT_FALSE(r.has_color);
  EXPECT_TRUE(std::any_of(r.notes.begin(), r.notes.end(), [](const std::string& n) {
    return n.find("re-orthonormalised 25 rotations") != std::string::npos;
  }));
  const RecordingReader rec(dir / "rec");
  EXPECT_EQ(rec.calibration().camera.fx, 585.0);
  EXPECT_EQ(rec.calibration().camera.cx, 320.0);
  const DepthImage first = rec.read_frame(0).depth;
  EXPECT_EQ(median_valid(first), 1800);
  const GroundTruth gt = *rec.ground_truth();
  for (const FrameTruth& f : gt.frames) EXPECT_TRUE(is_rigid(f.T_world_camera.matrix(), 1e-12));
  // The repair moves the rotation by no more than the file's rounding.
  const Eigen::Matrix3d R0 = gt.find(0)->T_world_camera.linear();
  EXPECT_NEAR(R0(0, 0), 7.0352107e-001, 2e-4);
  EXPECT_EQ(gt.find(0)->T_world_camera.translation(), Eigen::Vector3d(-9.1287065e-001, -3.4388667e-001, 7.5986093e-001));
  // Motion from frame 150. SOURCE.md's angles (1.4 and 3.5 degrees) come from acos((trace - 1) / 2) on the raw
  // matrices, which their 1.5e-4 orthogonality error inflates at small angles; the antisymmetric part of R0^T R1
  // gives 0.750 and 3.326 degrees for the raw matrices too.
  EXPECT_NEAR(motion_deg(gt, 0, 1), 0.750, 0.002);  // 150 -> 151
  EXPECT_NEAR(motion_mm(gt, 0, 1), 2.14, 0.01);
  EXPECT_NEAR(motion_deg(gt, 0, 5), 3.326, 0.002);  // 150 -> 155
  EXPECT_NEAR(motion_mm(gt, 0, 5), 17.3, 0.1);
  EXPECT_NEAR(motion_mm(gt, 0, 24), 102.2, 0.1);    // 150 -> 174
  EXPECT_EQ(gt.scenario["source_frames"][0], "frame-000150.depth.png");
}

TEST(ImportRedwood, SampleWithColourAndTrajectory) {
  RECAL_SHARED_DATA_OR_SKIP(input, "open3d_redwood_livingroom1_sample");
  testing::TempDir dir;
  EXPECT_EQ(detect_dataset_format(input), DatasetFormat::kRedwood);
  const ImportResult r = import_dataset(input, dir / "rec");
  EXPECT_EQ(r.frames, 5u);
  EXPECT_EQ(r.frames_with_ground_truth, 5u);
  EXPECT_TRUE(r.has_color);
  const RecordingReader rec(dir / "rec");
  EXPECT_EQ(rec.calibration().camera.fx, 525.0);
  EXPECT_EQ(rec.calibration().camera.cx, 319.5);
  const Frame f = rec.read_frame(0);
  EXPECT_NEAR(median_valid(f.depth), 1861, 2);
  ASSERT_TRUE(f.color);
  const GroundTruth gt = *rec.ground_truth();
  EXPECT_NEAR(motion_deg(gt, 0, 4), 3.0, 0.1);
  EXPECT_NEAR(motion_mm(gt, 0, 4), 98, 1.0);
  EXPECT_EQ(gt.find(0)->T_world_camera(0, 3), -0.31057997014702826);
}

TEST(ImportRedwood, MaxFramesKeepsTheFirstOnes) {
  RECAL_SHARED_DATA_OR_SKIP(input, "open3d_redwood_livingroom1_sample");
  testing::TempDir dir;
  ImportOptions options;
  options.max_frames = 2;
  const ImportResult r = import_dataset(input, dir / "rec", options);
  EXPECT_EQ(r.frames, 2u);
  EXPECT_EQ(RecordingReader(dir / "rec").frame_indices(), (std::vector<int>{0, 1}));
  EXPECT_EQ(RecordingReader(dir / "rec").ground_truth()->frames.size(), 2u);
}

TEST(ImportAzureMkv, DepthAndIrTracksAndFactoryIntrinsics) {
  RECAL_SHARED_DATA_OR_SKIP(input, "azure_kinect_pyk4a_recording/recording.mkv");
  testing::TempDir dir;
  EXPECT_EQ(detect_dataset_format(input), DatasetFormat::kAzureMkv);
  const ImportResult r = import_dataset(input, dir / "rec");
  EXPECT_EQ(r.frames, 1u);
  EXPECT_TRUE(r.has_ir);
  EXPECT_FALSE(r.has_color);
  EXPECT_EQ(r.frames_with_ground_truth, 0u);
  const RecordingReader rec(dir / "rec");
  const Intrinsics& k = rec.calibration().camera;
  EXPECT_EQ(k.width, 640);
  EXPECT_EQ(k.height, 576);
  // The attached calibration's normalised parameters, converted for NFOV_UNBINNED.
  EXPECT_NEAR(k.fx, 0.4927808940410614 * 1024, 1e-9);
  EXPECT_NEAR(k.cx, 0.5129697918891907 * 1024 - 192.5, 1e-9);
  EXPECT_NEAR(k.cy, 0.5169235467910767 * 1024 - 180.5, 1e-9);
  EXPECT_EQ(k.distortion.k4, 0.8896790742874146);
  EXPECT_EQ(k.distortion.p1, 2.0557534298859537e-05);
  EXPECT_EQ(k.distortion.p2, -7.210415787994862e-05);
  const Frame f = rec.read_frame(0);
  ASSERT_TRUE(f.ir);
  // Big-endian samples read as such: a desk-scale scene in millimetres, a plausible IR amplitude.
  EXPECT_EQ(count_nonzero(f.depth), 281945u);
  const std::uint16_t depth_median = median_valid(f.depth);
  EXPECT_GT(depth_median, 300);
  EXPECT_LT(depth_median, 4000);
  EXPECT_LT(median_valid(*f.ir), 5000);
  EXPECT_GT(f.timestamp_s, 0.0);
  EXPECT_FALSE(rec.ground_truth());
}

TEST(AzureIntrinsics, MatchTheSdkForAnotherDevice) {
  // The 14 factory parameters of a device and the NFOV_UNBINNED intrinsics the Azure Kinect SDK reported for it
  // (k4a_calibration_t, published in a public calibration dump), to the printed precision.
  const json calibration = {
      {"CalibrationInformation",
       {{"Cameras",
         {{{"Purpose", "CALIBRATION_CameraPurposeDepth"},
           {"SensorWidth", 1024},
           {"SensorHeight", 1024},
           {"Intrinsics",
            {{"ModelType", "CALIBRATION_LensDistortionModelBrownConrady"},
             {"ModelParameters",
              {0.5122697949409485, 0.49451231956481934, 0.4921168386936188, 0.4921667277812958, 3.1305770874023438,
               2.324939012527466, 0.1304156482219696, 3.458651542663574, 3.350114583969116, 0.6629416346549988, 0,
               0, -0.0000511557373101823, 0.00008132171933539212}}}}}}}}}};
  const Intrinsics k = azure_kinect_depth_intrinsics(calibration, AzureDepthMode::kNfovUnbinned, "test");
  EXPECT_NEAR(k.cx, 332.064270, 1e-5);
  EXPECT_NEAR(k.cy, 325.880615, 1e-5);
  EXPECT_NEAR(k.fx, 503.927643, 1e-5);
  EXPECT_NEAR(k.fy, 503.978729, 1e-5);
  EXPECT_NEAR(k.distortion.k3, 0.130416, 1e-6);
  EXPECT_NEAR(k.distortion.k6, 0.662942, 1e-6);
  EXPECT_NEAR(k.distortion.p1, 0.000081, 1e-6);
  EXPECT_NEAR(k.distortion.p2, -0.000051, 1e-6);
  // Binned modes halve the focal length and share the optical centre (in binned pixels, centres at integers).
  const Intrinsics b = azure_kinect_depth_intrinsics(calibration, AzureDepthMode::kNfov2x2Binned, "test");
  EXPECT_EQ(b.width, 320);
  EXPECT_NEAR(b.fx, k.fx / 2, 1e-9);
  EXPECT_NEAR(b.cx, (k.cx + 0.5) / 2 - 0.5, 1e-9);
  const Intrinsics w = azure_kinect_depth_intrinsics(calibration, AzureDepthMode::kWfovUnbinned, "test");
  EXPECT_NEAR(w.cx, k.cx + 192, 1e-9);
  EXPECT_EQ(azure_depth_mode_size(AzureDepthMode::kWfov2x2Binned), std::make_pair(512, 512));
}

TEST(AzureIntrinsics, BadCalibrationsNameTheField) {
  RECAL_SHARED_DATA_OR_SKIP(file, "azure_kinect_pyk4a_recording/calibration.json");
  const json good = json::parse(testing::read_file(file));
  const std::pair<std::function<void(json&)>, const char*> cases[] = {
      {[](json& j) { j.erase("CalibrationInformation"); }, "missing field CalibrationInformation"},
      {[](json& j) { j["CalibrationInformation"]["Cameras"][0]["Purpose"] = "x"; }, "no camera with Purpose"},
      {[](json& j) { j["CalibrationInformation"]["Cameras"][0]["Intrinsics"]["ModelType"] = "CALIBRATION_LensDistortionModelRational6KT"; },
       "Brown-Conrady model only"},
      {[](json& j) { j["CalibrationInformation"]["Cameras"][0]["Intrinsics"]["ModelParameters"][2] = nullptr; },
       "ModelParameters[2] must be a number"},
      {[](json& j) { j["CalibrationInformation"]["Cameras"][0]["Intrinsics"]["ModelParameters"].erase(13); },
       "must hold 14 numbers"},
      {[](json& j) { j["CalibrationInformation"]["Cameras"][0]["SensorWidth"] = 512; }, "1024x1024"},
  };
  for (const auto& [edit, expected] : cases) {
    json j = good;
    edit(j);
    const std::string message = error_of([&] { azure_kinect_depth_intrinsics(j, AzureDepthMode::kNfovUnbinned, "cal.json"); });
    EXPECT_NE(message.find("cal.json"), std::string::npos) << message;
    EXPECT_NE(message.find(expected), std::string::npos) << message;
  }
  EXPECT_THROW(azure_depth_mode_from_string("NFOV_4X4", "t"), Error);
}

TEST(IaiKinect2, ReadsBothDevices) {
  RECAL_SHARED_DATA_OR_SKIP(root, "kinect2_calib_iai_kinect2");
  // The device the core's Kinect v2 default was taken from.
  EXPECT_EQ(read_iai_kinect2_intrinsics(root / "299150235147/calib_ir.yaml"), Intrinsics::kinect_v2());
  const Intrinsics other = read_intrinsics_file(root / "196605135147/calib_ir.yaml");
  EXPECT_EQ(other.width, 512);
  EXPECT_EQ(other.height, 424);
  EXPECT_NEAR(other.fx, 366.948, 1e-3);
  EXPECT_NEAR(other.cy, 207.699, 1e-3);
  EXPECT_NEAR(other.distortion.k3, 0.10524, 1e-5);
  const Intrinsics colour = read_iai_kinect2_intrinsics(root / "196605135147/calib_color.yaml");
  EXPECT_EQ(colour.width, 1920);
  EXPECT_EQ(colour.height, 1080);
}

TEST(IaiKinect2, BadFilesAreNamed) {
  testing::TempDir dir;
  const std::pair<std::string, const char*> cases[] = {
      {"%YAML:1.0\ndistortionCoefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [0,0,0,0,0]\n",
       "missing field cameraMatrix"},
      {"%YAML:1.0\ncameraMatrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [300, 0, 256, 0, 300, 212, 0, 0, 1]\n",
       "missing field distortionCoefficients"},
      {"%YAML:1.0\ncameraMatrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [-300, 0, 256, 0, 300, 212, 0, 0, 1]\n"
       "distortionCoefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [0,0,0,0,0]\n",
       "fx must be positive"},
      {"%YAML:1.0\ncameraMatrix: [unclosed\n", "calib_ir.yaml"},
      {"\x01\x02garbage", "calib_ir.yaml"},
  };
  for (const auto& [text, expected] : cases) {
    testing::write_file(dir / "calib_ir.yaml", text);
    const std::string message = error_of([&] { read_iai_kinect2_intrinsics(dir / "calib_ir.yaml"); });
    EXPECT_NE(message.find("calib_ir.yaml"), std::string::npos) << message;
    EXPECT_NE(message.find(expected), std::string::npos) << message;
  }
}

// ---- a TUM sequence written by the test -------------------------------------------------------------------------

// Four depth frames at 30 Hz, colour for three of them, ground truth at 100 Hz moving 1 m/s along x and turning
// about z, ending before the last depth frame.
class TumSequence : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(dir_ / "depth");
    fs::create_directories(dir_ / "rgb");
    const double t0 = 1305031102.0;
    std::string depth_list = "# depth maps\n# file: 'rgbd_dataset_test.bag'\n# timestamp filename\n";
    std::string rgb_list = "# color images\n";
    for (int i = 0; i < 4; ++i) {
      const double t = t0 + i / 30.0;
      const std::string name = std::to_string(i);
      DepthImage d(16, 12, static_cast<std::uint16_t>(5000 + 100 * i));
      write_png16(dir_ / ("depth/" + name + ".png"), d);
      char line[128];
      std::snprintf(line, sizeof line, "%.6f depth/%s.png\n", t, name.c_str());
      depth_list += line;
      if (i != 2) {
        write_color_png(dir_ / ("rgb/" + name + ".png"), ColorImage(16, 12, Rgb8{static_cast<std::uint8_t>(i), 0, 0}));
        std::snprintf(line, sizeof line, "%.6f rgb/%s.png\n", t + 0.004, name.c_str());
        rgb_list += line;
      }
    }
    testing::write_file(dir_ / "depth.txt", depth_list);
    testing::write_file(dir_ / "rgb.txt", rgb_list);
    std::string truth = "# ground truth trajectory\n";
    for (int k = 0; k <= 9; ++k) {  // 0 .. 90 ms: frame 3 at 100 ms has none
      const double t = t0 - 0.005 + k * 0.01;
      const double tt = t - t0;
      const Eigen::Quaterniond q(Eigen::AngleAxisd(0.5 * tt, Eigen::Vector3d::UnitZ()));
      char line[256];
      std::snprintf(line, sizeof line, "%.4f %.6f 0.5 1.5 %.9f %.9f %.9f %.9f\n", t, tt, q.x(), q.y(), q.z(), q.w());
      truth += line;
    }
    testing::write_file(dir_ / "groundtruth.txt", truth);
  }
  testing::TempDir scratch_;
  fs::path dir_ = scratch_ / "rgbd_dataset_test";
};

TEST_F(TumSequence, AssociatesColourAndInterpolatesGroundTruth) {
  EXPECT_EQ(detect_dataset_format(dir_), DatasetFormat::kTum);
  const ImportResult r = import_dataset(dir_, scratch_ / "rec");
  EXPECT_EQ(r.frames, 4u);
  EXPECT_EQ(r.frames_with_ground_truth, 3u);
  const RecordingReader rec(scratch_ / "rec");
  EXPECT_EQ(rec.calibration().depth_scale_m, 0.0002);
  EXPECT_TRUE(rec.read_frame(0).color);
  EXPECT_FALSE(rec.read_frame(2).color);  // its colour image is missing from rgb.txt
  EXPECT_EQ(rec.read_frame(3).color->at(0, 0)[0], 3);
  EXPECT_EQ(rec.read_frame(1).depth.at(0, 0), 5100);
  EXPECT_NEAR(rec.read_frame(1).timestamp_s, 1305031102.0 + 1 / 30.0, 1e-6);
  const GroundTruth gt = *rec.ground_truth();
  EXPECT_EQ(gt.find(3), nullptr);
  const FrameTruth* f2 = gt.find(2);
  ASSERT_NE(f2, nullptr);
  // Linear motion interpolates exactly: x = t - t0 and a yaw of 0.5 rad/s.
  EXPECT_NEAR(f2->T_world_camera.translation().x(), 2 / 30.0, 1e-5);
  EXPECT_NEAR(rotation_angle_rad(f2->T_world_camera), 0.5 * 2 / 30.0, 1e-6);
  EXPECT_EQ(rec.calibration().T_world_camera.matrix(), gt.find(0)->T_world_camera.matrix());
}

TEST_F(TumSequence, IntrinsicsOverrideMustFitTheImages) {
  ImportOptions options;
  options.intrinsics = Intrinsics::kinect_v2();
  const std::string message = error_of([&] { import_dataset(dir_, scratch_ / "rec", options); });
  EXPECT_NE(message.find("512x424 camera but the dataset's depth images are 16x12"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(scratch_ / "rec"));  // nothing left behind
  Intrinsics small = Intrinsics::kinect_v2();
  small.width = 16;
  small.height = 12;
  options.intrinsics = small;
  import_dataset(dir_, scratch_ / "rec", options);
  EXPECT_EQ(RecordingReader(scratch_ / "rec").calibration().camera, small);
}

TEST_F(TumSequence, BrokenListsAreNamed) {
  testing::write_file(dir_ / "groundtruth.txt", "1305031102.0 1 2 3 0 0 0\n");
  EXPECT_NE(error_of([&] { import_dataset(dir_, scratch_ / "rec"); })
                .find("groundtruth.txt: line 1: expected \"timestamp tx ty tz qx qy qz qw\""),
            std::string::npos);
  testing::write_file(dir_ / "groundtruth.txt", "1305031102.0 1 2 3 0 0 0 0\n");
  EXPECT_NE(error_of([&] { import_dataset(dir_, scratch_ / "rec"); }).find("quaternion has norm 0"),
            std::string::npos);
  fs::remove(dir_ / "groundtruth.txt");  // optional
  testing::write_file(dir_ / "depth.txt", "1305031102.0 depth/0.png\nabc depth/1.png\n");
  EXPECT_NE(error_of([&] { import_dataset(dir_, scratch_ / "rec"); }).find("depth.txt: line 2: \"abc\""),
            std::string::npos);
  testing::write_file(dir_ / "depth.txt", "1305031102.0 depth/missing.png\n");
  EXPECT_NE(error_of([&] { import_dataset(dir_, scratch_ / "rec"); }).find("missing.png: file does not exist"),
            std::string::npos);
  write_color_png(dir_ / "depth/0.png", ColorImage(16, 12));
  testing::write_file(dir_ / "depth.txt", "1305031102.0 depth/0.png\n");
  EXPECT_NE(error_of([&] { import_dataset(dir_, scratch_ / "rec"); }).find("expected a 16-bit"), std::string::npos);
  EXPECT_FALSE(fs::exists(scratch_ / "rec"));
}

// ---- other bad input ---------------------------------------------------------------------------------------------

TEST(ImportBadInput, OutputAndFormatProblems) {
  testing::TempDir dir;
  testing::write_file(dir / "out/keep.txt", "x");
  testing::write_file(dir / "in/notes.txt", "x");
  EXPECT_NE(error_of([&] { detect_dataset_format(dir / "in"); }).find("cannot tell the dataset layout"),
            std::string::npos);
  EXPECT_NE(error_of([&] { detect_dataset_format(dir / "in/notes.txt"); }).find("cannot tell the dataset format"),
            std::string::npos);
  EXPECT_NE(error_of([&] { detect_dataset_format(dir / "absent"); }).find("does not exist"), std::string::npos);
  EXPECT_THROW(dataset_format_from_string("bag"), Error);
  EXPECT_EQ(dataset_format_from_string("7scenes"), DatasetFormat::kSevenScenes);
  ImportOptions options;
  options.format = DatasetFormat::kRedwood;
  fs::create_directories(dir / "in/depth");
  EXPECT_NE(error_of([&] { import_dataset(dir / "in", dir / "out", options); }).find("not an empty directory"),
            std::string::npos);
  EXPECT_NE(error_of([&] { import_dataset(dir / "in", dir / "new", options); }).find("holds no numbered .png"),
            std::string::npos);
}

TEST(ImportBadInput, TruncatedAndGarbageMkv) {
  RECAL_SHARED_DATA_OR_SKIP(input, "azure_kinect_pyk4a_recording/recording.mkv");
  testing::TempDir dir;
  const std::string bytes = testing::read_file(input);
  // Cut in the header, in the DEPTH block and in the IR block (the last one).
  for (std::size_t keep : {std::size_t{0}, std::size_t{100}, std::size_t{6000}, bytes.size() / 2, bytes.size() - 1000}) {
    SCOPED_TRACE(keep);
    testing::write_file(dir / "cut.mkv", bytes.substr(0, keep));
    const std::string message = error_of([&] { import_dataset(dir / "cut.mkv", dir / "rec"); });
    EXPECT_NE(message.find("cut.mkv"), std::string::npos) << message;
    EXPECT_FALSE(fs::exists(dir / "rec"));
  }
  testing::write_file(dir / "garbage.mkv", std::string(5000, '\x42'));
  EXPECT_NE(error_of([&] { import_dataset(dir / "garbage.mkv", dir / "rec"); }).find("garbage.mkv"),
            std::string::npos);
}

TEST(ImportBadInput, SevenScenesPoseThatIsNoRotation) {
  testing::TempDir dir;
  fs::create_directories(dir / "seq");
  write_png16(dir / "seq/frame-000000.depth.png", DepthImage(8, 6, 1000));
  testing::write_file(dir / "seq/frame-000000.pose.txt", "1 0 0 0\n0 1.1 0 0\n0 0 1 0\n0 0 0 1\n");
  const std::string message = error_of([&] { import_dataset(dir / "seq", dir / "rec"); });
  EXPECT_NE(message.find("frame-000000.pose.txt: pose is not a rotation"), std::string::npos) << message;
  testing::write_file(dir / "seq/frame-000000.pose.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n");
  EXPECT_NE(error_of([&] { import_dataset(dir / "seq", dir / "rec"); }).find("expected a 4x4 matrix"),
            std::string::npos);
  // Without camera-intrinsics.txt the 7-Scenes defaults are used, and said.
  testing::write_file(dir / "seq/frame-000000.pose.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  const ImportResult r = import_dataset(dir / "seq", dir / "rec");
  EXPECT_TRUE(std::any_of(r.notes.begin(), r.notes.end(), [](const std::string& n) {
    return n.find("no camera-intrinsics.txt") != std::string::npos;
  }));
}

}  // namespace
}  // namespace recal
