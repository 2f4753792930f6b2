#include "recal/features/feature_config.hpp"

#include <gtest/gtest.h>

#include "recal/core/error.hpp"

namespace recal {
namespace {

TEST(FeatureConfig, ParsesDetectorDescriptorAndParameters) {
  const FeatureConfig c = parse_feature_config("FAST+BRIEF:threshold=15,bits=512,max=300");
  EXPECT_EQ(c.detector, "fast");
  EXPECT_EQ(c.descriptor, "brief");
  EXPECT_EQ(c.max_features, 300);
  ASSERT_TRUE(c.threshold.has_value());
  EXPECT_DOUBLE_EQ(*c.threshold, 15.0);
  EXPECT_DOUBLE_EQ(c.param("bits", 0), 512.0);
  EXPECT_FALSE(c.tone_map.has_value());
}

TEST(FeatureConfig, AliasesOfTheStudysNames) {
  const FeatureConfig surf128 = parse_feature_config("surf128");
  EXPECT_EQ(surf128.detector, "surf");
  EXPECT_DOUBLE_EQ(surf128.param("extended", 0), 1.0);
  const FeatureConfig usurf = parse_feature_config("usurf");
  EXPECT_DOUBLE_EQ(usurf.param("upright", 0), 1.0);
  EXPECT_DOUBLE_EQ(usurf.param("extended", 0), 0.0);
  const FeatureConfig brief = parse_feature_config("harris+brief128");
  EXPECT_EQ(brief.descriptor, "brief");
  EXPECT_DOUBLE_EQ(brief.param("bits", 0), 128.0);
  // The detector's own descriptor named explicitly is the same configuration.
  EXPECT_EQ(parse_feature_config("orb+orb").spec(), parse_feature_config("orb").spec());
}

TEST(FeatureConfig, DefaultDescriptors) {
  EXPECT_EQ(parse_feature_config("harris").effective_descriptor(), "brief");
  EXPECT_EQ(parse_feature_config("fast").effective_descriptor(), "brief");
  EXPECT_EQ(parse_feature_config("fast+orb").effective_descriptor(), "orb");
  EXPECT_EQ(parse_feature_config("sift").effective_descriptor(), "sift");
}

TEST(FeatureConfig, SpecRoundTrips) {
  for (const std::string spec : {"orb", "surf128:threshold=250.5", "fast+orb:max=0,threshold=12", "sift:tone=log,clahe=0",
                                 "harris+brief:bits=128,oriented=1,tone_gamma=1.8,threads=2"}) {
    const FeatureConfig a = parse_feature_config(spec);
    const FeatureConfig b = parse_feature_config(a.spec());
    EXPECT_EQ(a.spec(), b.spec()) << spec;
    EXPECT_EQ(a.detector, b.detector);
    EXPECT_EQ(a.params, b.params);
    EXPECT_EQ(a.max_features, b.max_features);
    EXPECT_EQ(a.num_threads, b.num_threads);
    EXPECT_EQ(a.tone_map.has_value(), b.tone_map.has_value());
  }
}

TEST(FeatureConfig, ToneMapKeysStartFromTheDetectorsDefault) {
  const FeatureConfig c = parse_feature_config("orb:tone=log");
  ASSERT_TRUE(c.tone_map.has_value());
  EXPECT_EQ(c.tone_map->curve, ToneCurve::kLog);
  EXPECT_EQ(c.tone_map->clahe, default_tone_map("orb").clahe);
  EXPECT_FALSE(parse_feature_config("orb:tone=log,clahe=0").tone_map->clahe);
}

TEST(FeatureConfig, RejectsWhatCannotWork) {
  EXPECT_THROW(parse_feature_config("mser"), Error);
  EXPECT_THROW(parse_feature_config(""), Error);
  EXPECT_THROW(parse_feature_config("sift+brief"), Error);       // sift describes itself
  EXPECT_THROW(parse_feature_config("orb:bits=256"), Error);     // a BRIEF key on ORB
  EXPECT_THROW(parse_feature_config("surf:octave=3"), Error);    // typo of octaves
  EXPECT_THROW(parse_feature_config("orb:max=-1"), Error);
  EXPECT_THROW(parse_feature_config("orb:max=1.5"), Error);
  EXPECT_THROW(parse_feature_config("orb:threshold=abc"), Error);
  EXPECT_THROW(parse_feature_config("orb:threshold"), Error);
  EXPECT_THROW(parse_feature_config("orb:tone=sqrt"), Error);
  EXPECT_THROW(parse_feature_config("orb:tone_low=90,tone_high=10"), Error);
  EXPECT_THROW(parse_feature_config("fast+"), Error);
  try {
    parse_feature_config("surf:octave=3");
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("octaves"), std::string::npos) << "the message lists the valid keys";
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
  }
}

TEST(FeatureConfig, ListsEveryDetectorOfTheStudy) {
  const std::vector<std::string>& names = detector_names();
  for (const char* name : {"harris", "fast", "sift", "surf", "orb", "brisk", "akaze", "kaze"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
  }
  EXPECT_EQ(descriptor_names("fast"), (std::vector<std::string>{"brief", "orb"}));
}

}  // namespace
}  // namespace recal
