// The saved reference model (reference_model_file.hpp): read back, it gives the recalibration a built model gives,
// bit for bit; a damaged, truncated or stale file is never used but built again; the calibration beside it is
// never touched.

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "recal/core/error.hpp"
#include "recal/features/keypoint_registration.hpp"
#include "recal/io/calibration_io.hpp"
#include "recal/pipeline/recalibrator.hpp"
#include "recal/pipeline/reference_model_file.hpp"
#include "recal/pipeline/reference_recording.hpp"
#include "recal/sim/scenario_writer.hpp"
#include "scenario_fixture.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

namespace fs = std::filesystem;
using testing::make_pipeline_scenario;

template <typename T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void expect_same_cloud(const PointCloud& a, const PointCloud& b) {
  EXPECT_TRUE(same_bits(a.points, b.points));
  EXPECT_TRUE(same_bits(a.normals, b.normals));
  EXPECT_TRUE(same_bits(a.intensities, b.intensities));
  EXPECT_TRUE(same_bits(a.valid, b.valid));
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
}

void expect_same_keypoints(const KeypointFrame& a, const KeypointFrame& b) {
  ASSERT_EQ(a.features.keypoints.size(), b.features.keypoints.size());
  for (std::size_t i = 0; i < a.features.keypoints.size(); ++i) {
    EXPECT_EQ(a.features.keypoints[i].pt, b.features.keypoints[i].pt);
    EXPECT_EQ(a.features.keypoints[i].response, b.features.keypoints[i].response);
  }
  EXPECT_EQ(cv::norm(a.features.descriptors, b.features.descriptors, cv::NORM_L1), 0.0);
  EXPECT_EQ(cv::norm(a.image8, b.image8, cv::NORM_L1), 0.0);
  EXPECT_TRUE(same_bits(a.points, b.points));
  EXPECT_EQ(a.lifter->rays().x(), b.lifter->rays().x());
}

ReferenceModelKey key_of(const ReferenceModel& model, const ReferenceOptions& options) {
  return {1, calibration_checksum(model.calibration()), model_options_checksum(options, model.calibration()), "x"};
}

// A scenario's model saved with default options to DIR/cell.refmodel.
struct SavedScenario {
  SavedScenario(const char* variant, std::uint64_t seed) : s(make_pipeline_scenario("camera-bump", variant, seed)) {
    save_reference_model(file, *s.reference, key_of(*s.reference, options));
  }
  testing::PipelineScenario s;
  testing::TempDir dir;
  fs::path file = dir / "cell.refmodel";
  ReferenceOptions options;
};

TEST(ReferenceModelFile, AModelReadBackGivesTheSameRecalibrationBitForBit) {
  const SavedScenario saved_scenario("x10", 3);
  const testing::PipelineScenario& s = saved_scenario.s;
  const fs::path& file = saved_scenario.file;
  const ReferenceOptions& options = saved_scenario.options;
  const SavedReferenceModel saved(file);
  EXPECT_EQ(saved.key(), key_of(*s.reference, options));
  const auto loaded = saved.model(s.reference->calibration(), options);

  EXPECT_TRUE(same_bits(loaded->depth().pixels, s.reference->depth().pixels));
  expect_same_cloud(loaded->cloud(), s.reference->cloud());
  expect_same_cloud(loaded->workspace_cloud(), s.reference->workspace_cloud());
  EXPECT_EQ(loaded->workspace_mask(), s.reference->workspace_mask());
  EXPECT_EQ(loaded->median_depth_m(), s.reference->median_depth_m());
  EXPECT_EQ(loaded->patches().plane_of_pixel, s.reference->patches().plane_of_pixel);
  ASSERT_EQ(loaded->keypoint_detectors().size(), s.reference->keypoint_detectors().size());
  for (std::size_t i = 0; i < loaded->keypoint_detectors().size(); ++i) {
    const ReferenceKeypoints& read = loaded->keypoint_detectors()[i];
    const ReferenceKeypoints& built = s.reference->keypoint_detectors()[i];
    expect_same_keypoints(*read.whole_frame, *built.whole_frame);
    expect_same_keypoints(*read.workspace, *built.workspace);
  }

  const RecalibrationResult built = Recalibrator(s.reference).recalibrate(s.current());
  const RecalibrationResult read = Recalibrator(loaded).recalibrate(s.current());
  ASSERT_TRUE(built.accepted) << built.explanation;
  EXPECT_EQ(read.accepted, built.accepted);
  EXPECT_TRUE(read.T_reference_current.matrix() == built.T_reference_current.matrix());
  EXPECT_EQ(read.keypoint_inliers, built.keypoint_inliers);
  EXPECT_EQ(read.fine.iterations, built.fine.iterations);
}

TEST(ReferenceModelFile, ATruncatedOrFlippedFileIsDetected) {
  const SavedScenario saved_scenario("x5", 2);
  const testing::PipelineScenario& s = saved_scenario.s;
  const fs::path& file = saved_scenario.file;
  const ReferenceOptions& options = saved_scenario.options;
  const std::string good = testing::read_file(file);
  auto fails = [&](const std::string& bytes) {
    testing::write_file(file, bytes);
    try {
      SavedReferenceModel(file).model(s.reference->calibration(), options);
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
      return true;
    }
    return false;
  };
  EXPECT_TRUE(fails(good.substr(0, good.size() / 2)));
  EXPECT_TRUE(fails(good.substr(0, 20)));
  EXPECT_TRUE(fails(""));
  for (std::size_t at : {std::size_t{3}, std::size_t{30}, good.size() / 3, good.size() - 20}) {
    std::string flipped = good;
    flipped[at] = static_cast<char>(flipped[at] ^ 0x10);
    EXPECT_TRUE(fails(flipped)) << "byte " << at;
  }
  EXPECT_FALSE(fails(good));
}

// The body is decoded as it is read and its checksum checked at the end, so damage anywhere in it, counts and
// shapes included, must be an error naming the file: never a crash, nor an allocation beyond the file's size.
TEST(ReferenceModelFile, DamageAnywhereInTheBodyIsAnErrorNamingTheFile) {
  const SavedScenario saved_scenario("x5", 5);
  const testing::PipelineScenario& s = saved_scenario.s;
  const fs::path& file = saved_scenario.file;
  const std::string good = testing::read_file(file);
  constexpr int kPlaces = 24;
  for (int k = 0; k < kPlaces; ++k) {
    const std::size_t at = 64 + (good.size() - 72) * static_cast<std::size_t>(k) / kPlaces;
    std::string damaged = good;
    damaged.replace(at, 8, 8, '\xff');  // a count, a size or a shape becomes huge, or data changes
    if (damaged == good) damaged.replace(at, 8, 8, '\x01');  // bytes that were 0xff already (a bright image)
    testing::write_file(file, damaged);
    try {
      SavedReferenceModel(file).model(s.reference->calibration(), saved_scenario.options);
      ADD_FAILURE() << "damage at byte " << at << " was not found";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
    }
  }
}

TEST(ReferenceModelFile, SavedBesideItsCalibrationNeverInItsPlace) {
  EXPECT_EQ(saved_model_path("/cell/calibration.json"), fs::path("/cell/calibration.refmodel"));
  EXPECT_EQ(saved_model_path("/cell/a.yaml"), fs::path("/cell/a.refmodel"));
  EXPECT_EQ(saved_model_path("/cell/a.refmodel"), fs::path("/cell/a.refmodel.refmodel"));
}

class SavedModelLoad : public ::testing::Test {
 protected:
  void SetUp() override {
    scenario_ = sim::make_scenario("camera-bump", "x10", 4);
    sim::write_scenario(scenario_, dir_.path());
    reference_ = dir_ / "reference";
    model_file_ = saved_model_path(reference_ / "calibration.json");
  }
  ReferenceModelLoad load(const std::optional<GivenCalibration>& given = std::nullopt,
                          const ReferenceOptions& options = {}) const {
    const RecordingReader recording(reference_);
    const fs::path file = given ? saved_model_path(given->file) : model_file_;
    return load_or_build_reference_model(recording, given, options, file, 3);
  }
  RecalibrationResult recalibrate(const std::shared_ptr<const ReferenceModel>& model) const {
    return Recalibrator(model).recalibrate(scenario_.current.frames.front().frame);
  }

  sim::ScenarioResult scenario_;
  testing::TempDir dir_;
  fs::path reference_, model_file_;
};

TEST_F(SavedModelLoad, BuiltAndSavedOnceThenLoadedWithTheSamePose) {
  const ReferenceModelLoad first = load();
  EXPECT_FALSE(first.provenance.loaded);
  EXPECT_EQ(first.provenance.rebuilt_because, "no saved model yet");
  EXPECT_TRUE(first.provenance.save_error.empty()) << first.provenance.save_error;
  ASSERT_TRUE(fs::exists(model_file_));
  const ReferenceModelLoad second = load();
  EXPECT_TRUE(second.provenance.loaded) << second.provenance.rebuilt_because;
  EXPECT_NE(second.provenance.describe().find("loaded from"), std::string::npos);
  const RecalibrationResult built = recalibrate(first.model);
  const RecalibrationResult read = recalibrate(second.model);
  ASSERT_TRUE(built.accepted) << built.explanation;
  EXPECT_TRUE(read.T_reference_current.matrix() == built.T_reference_current.matrix());
  EXPECT_TRUE(read.T_world_camera.matrix() == built.T_world_camera.matrix());
  // The plain build gives the same model as well.
  const auto plain = load_reference_model(RecordingReader(reference_), std::nullopt, ReferenceOptions{}, 3);
  EXPECT_TRUE(recalibrate(plain).T_reference_current.matrix() == built.T_reference_current.matrix());
}

TEST_F(SavedModelLoad, ADamagedFileIsRebuiltAndReplacedWithOneMessage) {
  load();
  const std::string calibration = testing::read_file(reference_ / "calibration.json");
  std::string bytes = testing::read_file(model_file_);
  testing::write_file(model_file_, bytes.substr(0, bytes.size() - 1000));
  const ReferenceModelLoad truncated = load();
  EXPECT_FALSE(truncated.provenance.loaded);
  EXPECT_NE(truncated.provenance.rebuilt_because.find("damaged"), std::string::npos)
      << truncated.provenance.rebuilt_because;
  EXPECT_NE(truncated.provenance.rebuilt_because.find(model_file_.string()), std::string::npos);
  EXPECT_TRUE(load().provenance.loaded);  // replaced by a good one

  bytes = testing::read_file(model_file_);
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 1);
  testing::write_file(model_file_, bytes);
  const ReferenceModelLoad flipped = load();
  EXPECT_FALSE(flipped.provenance.loaded);
  EXPECT_NE(flipped.provenance.rebuilt_because.find("checksum"), std::string::npos)
      << flipped.provenance.rebuilt_because;
  testing::write_file(model_file_, "not a model");
  EXPECT_FALSE(load().provenance.loaded);
  EXPECT_EQ(testing::read_file(reference_ / "calibration.json"), calibration);  // the calibration is never touched
}

TEST_F(SavedModelLoad, AChangedCalibrationOrReferenceOrOptionsInvalidatesIt) {
  load();
  // Another calibration file for the same camera: its own saved model, built once.
  Calibration changed = RecordingReader(reference_).calibration();
  changed.depth_noise.a_mm *= 2;
  const fs::path given_file = dir_ / "cell.json";
  write_calibration(given_file, changed);
  const GivenCalibration given{changed, given_file};
  EXPECT_FALSE(load(given).provenance.loaded);
  EXPECT_TRUE(load(given).provenance.loaded);
  // The calibration edited in place: the model of the old one is stale.
  changed.depth_noise.a_mm *= 2;
  write_calibration(given_file, changed);
  const ReferenceModelLoad stale = load(GivenCalibration{changed, given_file});
  EXPECT_FALSE(stale.provenance.loaded);
  EXPECT_EQ(stale.provenance.rebuilt_because, "the calibration changed");
  EXPECT_EQ(stale.model->calibration().depth_noise.a_mm, changed.depth_noise.a_mm);

  ReferenceOptions options;
  options.patches.patch_px = 16;
  EXPECT_EQ(load(std::nullopt, options).provenance.rebuilt_because, "the options that shape the model changed");
  options.num_threads = 2;  // threads do not change a model
  EXPECT_TRUE(load(std::nullopt, options).provenance.loaded);

  // A reference frame replaced by another (the current one).
  fs::copy_file(dir_ / "current" / "ir" / "000000.png", reference_ / "ir" / "000000.png",
                fs::copy_options::overwrite_existing);
  EXPECT_EQ(load(std::nullopt, options).provenance.rebuilt_because, "the reference frames changed");
}

}  // namespace
}  // namespace recal
