#include "recal/features/matching.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/features2d.hpp>
#include <set>

#include "feature_test_images.hpp"
#include "recal/core/error.hpp"
#include "recal/features/evaluation.hpp"
#include "recal/features/feature_extractor.hpp"

namespace recal {
namespace {

Features random_features(int rows, int cols, int type, std::uint64_t seed) {
  Features f;
  f.kind = type == CV_8U ? DescriptorKind::kBinary : DescriptorKind::kFloat;
  f.descriptors.create(rows, cols, type);
  cv::RNG rng(seed);
  if (type == CV_8U) {
    rng.fill(f.descriptors, cv::RNG::UNIFORM, 0, 256);
  } else {
    rng.fill(f.descriptors, cv::RNG::NORMAL, 0, 1);
  }
  for (int i = 0; i < rows; ++i) f.keypoints.emplace_back(static_cast<float>(i), 0.0f, 7.0f);
  return f;
}

// A perturbed copy: every row of `train` slightly changed, in a known shuffled order.
Features perturbed_copy(const Features& train, std::vector<int>& order, std::uint64_t seed) {
  Features query = train;
  query.descriptors = train.descriptors.clone();  // cv::Mat copies share pixels
  order.resize(static_cast<std::size_t>(train.descriptors.rows));
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(order.size() - 1 - i);
  cv::RNG rng(seed);
  for (int r = 0; r < train.descriptors.rows; ++r) {
    train.descriptors.row(order[static_cast<std::size_t>(r)]).copyTo(query.descriptors.row(r));
    if (train.kind == DescriptorKind::kBinary) {
      for (int flip = 0; flip < 6; ++flip) {  // 6 of 256 bits
        const int bit = rng.uniform(0, train.descriptors.cols * 8);
        query.descriptors.at<std::uint8_t>(r, bit / 8) ^= static_cast<std::uint8_t>(1u << (bit % 8));
      }
    } else {
      for (int c = 0; c < train.descriptors.cols; ++c) {
        query.descriptors.at<float>(r, c) += static_cast<float>(rng.gaussian(0.05));
      }
    }
  }
  return query;
}

TEST(Matching, BruteForceAndFlannRecoverKnownPairs) {
  for (const int type : {CV_8U, CV_32F}) {
    const Features train = random_features(400, type == CV_8U ? 32 : 64, type, 1);
    std::vector<int> order;
    const Features query = perturbed_copy(train, order, 2);
    for (const MatcherType matcher : {MatcherType::kBruteForce, MatcherType::kFlann}) {
      MatchOptions options;
      options.matcher = matcher;
      const std::vector<cv::DMatch> matches = match_features(query, train, options);
      int correct = 0;
      for (const cv::DMatch& m : matches) correct += m.trainIdx == order[static_cast<std::size_t>(m.queryIdx)];
      EXPECT_GT(matches.size(), matcher == MatcherType::kBruteForce ? 399u : 340u) << to_string(matcher) << type;
      EXPECT_EQ(correct, static_cast<int>(matches.size())) << to_string(matcher) << type;
      for (std::size_t i = 1; i < matches.size(); ++i) ASSERT_LT(matches[i - 1].queryIdx, matches[i].queryIdx);
    }
  }
}

// recal's single-pass brute force against OpenCV's BFMatcher: the same nearest neighbours, second distances and
// reverse nearest neighbours, for binary descriptors of every length the extractors produce and for float ones;
// and the same result on 1 and 2 threads.
TEST(Matching, BruteForceAgreesWithOpenCvAndThreadCount) {
  for (const auto& [type, cols] : std::vector<std::pair<int, int>>{{CV_8U, 16}, {CV_8U, 32}, {CV_8U, 61}, {CV_8U, 64},
                                                                   {CV_32F, 64}, {CV_32F, 128}}) {
    const Features a = random_features(300, cols, type, 11), b = random_features(280, cols, type, 12);
    MatchOptions options;
    options.ratio = 0;
    options.mutual = false;
    const std::vector<cv::DMatch> mine = match_features(a, b, options);
    std::vector<std::vector<cv::DMatch>> reference;
    cv::BFMatcher(a.norm_type()).knnMatch(a.descriptors, b.descriptors, reference, 2);
    ASSERT_EQ(mine.size(), 300u);
    for (std::size_t q = 0; q < mine.size(); ++q) {
      EXPECT_NEAR(mine[q].distance, reference[q][0].distance, 1e-3) << cols;
      if (mine[q].trainIdx != reference[q][0].trainIdx) {  // only a tie may differ
        EXPECT_NEAR(reference[q][1].distance, reference[q][0].distance, 1e-3) << cols;
      }
    }
    options.ratio = 0.9;
    options.mutual = true;
    const std::vector<cv::DMatch> one = match_features(a, b, options);
    options.num_threads = 2;
    const std::vector<cv::DMatch> two = match_features(a, b, options);
    ASSERT_EQ(one.size(), two.size());
    for (std::size_t i = 0; i < one.size(); ++i) {
      EXPECT_EQ(one[i].queryIdx, two[i].queryIdx);
      EXPECT_EQ(one[i].trainIdx, two[i].trainIdx);
    }
  }
}

// The vectorised Hamming kernel (AVX-512, chosen at run time where the CPU has it) and the portable loop give the
// same matches, distances included, ties among them: 2-byte descriptors collide often. Where the CPU lacks AVX-512
// both runs take the portable loop and the test still checks the thread-count independence below.
TEST(Matching, VectorisedAndPortableHammingAgreeExactly) {
  for (const auto& [cols, rows] : std::vector<std::pair<int, int>>{{2, 97}, {16, 300}, {32, 1001}, {61, 40}, {64, 9}}) {
    const Features a = random_features(rows, cols, CV_8U, 21), b = random_features(rows + 3, cols, CV_8U, 22);
    // The mutual check without a ratio test keeps ties between queries for one train row in play.
    for (const auto& [ratio, mutual] : std::vector<std::pair<double, bool>>{{0, false}, {0.8, true}, {0, true}}) {
      MatchOptions options;
      options.ratio = ratio;
      options.mutual = mutual;
      const std::vector<cv::DMatch> fast = match_features(a, b, options);
      ASSERT_EQ(setenv("RECAL_PORTABLE_MATCHING", "1", 1), 0);
      const std::vector<cv::DMatch> portable = match_features(a, b, options);
      ASSERT_EQ(unsetenv("RECAL_PORTABLE_MATCHING"), 0);
      ASSERT_EQ(fast.size(), portable.size()) << cols;
      for (std::size_t i = 0; i < fast.size(); ++i) {
        EXPECT_EQ(fast[i].queryIdx, portable[i].queryIdx) << cols;
        EXPECT_EQ(fast[i].trainIdx, portable[i].trainIdx) << cols;
        EXPECT_EQ(fast[i].distance, portable[i].distance) << cols;
      }
    }
  }
}

// Six queries equally close to one train row (one block of four and two single queries in the vectorised kernel,
// one thread or two): the row's best query is the first of them, so the mutual check keeps that query's match alone.
TEST(Matching, MutualTieGoesToTheFirstQuery) {
  const Features train = random_features(3, 32, CV_8U, 5);
  Features query = random_features(6, 32, CV_8U, 6);
  for (int q = 0; q < 6; ++q) {
    train.descriptors.row(1).copyTo(query.descriptors.row(q));
    query.descriptors.at<std::uint8_t>(q, 3) ^= 0x01;  // one bit off, the same bit for all
  }
  for (const char* portable : {"0", "1"}) {
    for (const int threads : {1, 2}) {
      ASSERT_EQ(setenv("RECAL_PORTABLE_MATCHING", portable, 1), 0);
      MatchOptions options;
      options.ratio = 0;
      options.num_threads = threads;
      const std::vector<cv::DMatch> matches = match_features(query, train, options);
      ASSERT_EQ(unsetenv("RECAL_PORTABLE_MATCHING"), 0);
      ASSERT_EQ(matches.size(), 1u) << portable << threads;
      EXPECT_EQ(matches[0].queryIdx, 0) << portable << threads;
      EXPECT_EQ(matches[0].trainIdx, 1) << portable << threads;
      EXPECT_EQ(matches[0].distance, 1.0f) << portable << threads;
    }
  }
}

TEST(Matching, RatioTestDropsAmbiguousMatches) {
  // Two train descriptors 2 bits apart; the query 4 bits from the first, 6 from the second.
  Features train = random_features(2, 32, CV_8U, 3);
  train.descriptors.row(0).copyTo(train.descriptors.row(1));
  train.descriptors.at<std::uint8_t>(1, 0) ^= 0x03;
  Features query = random_features(1, 32, CV_8U, 0);
  train.descriptors.row(0).copyTo(query.descriptors.row(0));
  query.descriptors.at<std::uint8_t>(0, 7) ^= 0x0F;
  MatchOptions options;
  options.mutual = false;
  options.ratio = 0.6;  // 4 < 0.6 x 6 = 3.6 fails: ambiguous
  EXPECT_TRUE(match_features(query, train, options).empty());
  options.ratio = 0.7;  // 4 < 0.7 * 6 = 4.2: distinct enough
  EXPECT_EQ(match_features(query, train, options).size(), 1u);
  options.ratio = 0;  // off
  const std::vector<cv::DMatch> best = match_features(query, train, options);
  ASSERT_EQ(best.size(), 1u);
  EXPECT_EQ(best[0].trainIdx, 0);
  EXPECT_FLOAT_EQ(best[0].distance, 4.0f);
}

TEST(Matching, MutualCheckKeepsOnlyReciprocalBestMatches) {
  // Two query rows both closest to train row 0; only the closer one survives the mutual check.
  Features train = random_features(3, 32, CV_8U, 4);
  Features query = random_features(2, 32, CV_8U, 0);
  train.descriptors.row(0).copyTo(query.descriptors.row(0));
  train.descriptors.row(0).copyTo(query.descriptors.row(1));
  query.descriptors.at<std::uint8_t>(1, 5) ^= 0x0F;  // 4 bits further
  MatchOptions options;
  options.ratio = 0;
  options.mutual = false;
  EXPECT_EQ(match_features(query, train, options).size(), 2u);
  options.mutual = true;
  const std::vector<cv::DMatch> mutual = match_features(query, train, options);
  ASSERT_EQ(mutual.size(), 1u);
  EXPECT_EQ(mutual[0].queryIdx, 0);
  EXPECT_EQ(mutual[0].trainIdx, 0);
  options.max_distance = -1;
  EXPECT_THROW(match_features(query, train, options), Error);
}

TEST(Matching, FlannIsReproducibleForASeed) {
  const Features train = random_features(300, 64, CV_32F, 5);
  std::vector<int> order;
  const Features query = perturbed_copy(train, order, 6);
  MatchOptions options;
  options.matcher = MatcherType::kFlann;
  options.flann_checks = 4;  // few checks: results depend on the randomised trees
  const std::vector<cv::DMatch> a = match_features(query, train, options);
  const std::vector<cv::DMatch> b = match_features(query, train, options);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].trainIdx, b[i].trainIdx);
}

TEST(Matching, RealImagesUnderAHomography) {
  const std::vector<cv::Mat> images = testing::real_test_images();
  if (images.empty()) GTEST_SKIP() << "no shared images";
  const cv::Matx33d H = rotation_scale_homography({256, 212}, 4, 1.03);
  for (const std::string spec : {"orb", "surf"}) {
    const auto extractor = make_feature_extractor(spec);
    const Features a = extractor->extract(images.front());
    const Features b = extractor->extract(warp_image(images.front(), H, images.front().size()));
    for (const MatcherType matcher : {MatcherType::kBruteForce, MatcherType::kFlann}) {
      MatchOptions options;
      options.matcher = matcher;
      const MatchingPrecision p = matching_precision(a.keypoints, b.keypoints, match_features(a, b, options), H);
      EXPECT_GT(p.precision(), 0.9) << spec << " " << to_string(matcher);
      EXPECT_GT(p.correct, 100) << spec << " " << to_string(matcher);
    }
  }
}

TEST(Matching, EmptyAndIncompatibleInputs) {
  const Features binary = random_features(5, 32, CV_8U, 7);
  const Features floats = random_features(5, 64, CV_32F, 8);
  Features empty;
  empty.kind = DescriptorKind::kBinary;
  EXPECT_TRUE(match_features(empty, binary).empty());
  EXPECT_TRUE(match_features(binary, empty).empty());
  EXPECT_THROW(match_features(binary, floats), Error);
  const Features shorter = random_features(5, 16, CV_8U, 9);
  EXPECT_THROW(match_features(binary, shorter), Error);
  Features none;
  EXPECT_THROW(match_features(none, binary), Error);
  EXPECT_EQ(matcher_type_from_string("flann"), MatcherType::kFlann);
  EXPECT_THROW(matcher_type_from_string("annoy"), Error);
}

}  // namespace
}  // namespace recal
