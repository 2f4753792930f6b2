#pragma once
// Which keypoint detector and descriptor to run, by name and parameters.
//
// A configuration is written as one string, so the CLI, calibration.json (keypoint_detector) and experiments share
// it:   detector[+descriptor][:key=value,key=value...]
// e.g. "orb", "surf128", "fast+brief:threshold=15,bits=512", "harris+orb:max=500", "sift:tone=log,clahe=1".
//
// Detectors: harris, fast, sift, surf, orb, brisk, akaze, kaze (aliases: surf64, surf128, usurf, usurf64, usurf128).
// Descriptors: the detector's own for sift, surf, orb, brisk, akaze, kaze; brief (default) or orb for harris and
// fast (aliases brief128, brief256, brief512).
// Keys every detector takes: max (max_features, 0 = no limit), threshold (the detector's own threshold, see
// docs/FEATURES.md for its unit), and the tone-map keys tone (linear|log|gamma), tone_low, tone_high [%],
// tone_gamma, tone_log_gain, clahe (0|1), clahe_clip, clahe_tiles. Other keys are per method (listed by
// known_parameters()); an unknown key is an error, so a typo never passes silently.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "recal/features/tone_map_options.hpp"

namespace recal {

struct FeatureConfig {
  std::string detector = "orb";
  std::string descriptor;                ///< empty: the detector's own; brief for harris and fast
  int max_features = 1000;               ///< keep the strongest this many; 0 = no limit
  std::optional<double> threshold;       ///< the detector's own threshold; unset: its default
  std::map<std::string, double> params;  ///< method-specific parameters (see known_parameters())
  std::optional<ToneMapOptions> tone_map;  ///< unset: default_tone_map(detector)
  int num_threads = 1;                   ///< threads for recal's own SURF and BRIEF (OpenCV uses its own pool)

  /// The descriptor that runs: `descriptor`, or the detector's default.
  std::string effective_descriptor() const;
  ToneMapOptions effective_tone_map() const { return tone_map ? *tone_map : default_tone_map(detector); }
  /// A parameter's value, or `fallback` when not given.
  double param(const std::string& key, double fallback) const;
  /// Throws recal::Error (kUsage) for an unknown detector, an unsupported detector + descriptor pair, an unknown
  /// parameter, a negative max_features, a non-finite threshold or a bad tone map. Method-specific ranges (BRIEF
  /// bits, SURF octaves, ...) are checked when the extractor is made.
  void validate() const;
  /// The canonical spec string: parse_feature_config(spec()) gives back an equal configuration (tone map
  /// included when set).
  std::string spec() const;
};

/// Parses "detector[+descriptor][:key=value,...]"; throws recal::Error (kUsage) naming the bad part.
FeatureConfig parse_feature_config(const std::string& spec);

/// The detector names recal knows, in the order of docs/FEATURES.md.
const std::vector<std::string>& detector_names();
/// The descriptors `detector` can be paired with (its default first).
std::vector<std::string> descriptor_names(const std::string& detector);
/// Method-specific parameter keys accepted for this detector + descriptor pair.
std::vector<std::string> known_parameters(const std::string& detector, const std::string& descriptor);

}  // namespace recal
