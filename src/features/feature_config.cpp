#include "recal/features/feature_config.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "recal/core/error.hpp"

namespace recal {
namespace {

[[noreturn]] void fail(const std::string& what) { throw Error("feature config: " + what, ErrorKind::kUsage); }

std::string trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t");
  if (begin == std::string::npos) return "";
  const auto end = s.find_last_not_of(" \t");
  return s.substr(begin, end - begin + 1);
}

std::vector<std::string> split(const std::string& s, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream stream(s);
  while (std::getline(stream, part, separator)) parts.push_back(trim(part));
  return parts;
}

double parse_number(const std::string& key, const std::string& text) {
  std::size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(value)) fail("'" + key + "=" + text + "' is not a number");
  return value;
}

// Shortest decimal text that reads back as the same double.
std::string format_number(double value) {
  for (int precision = 6; precision <= 17; ++precision) {
    std::ostringstream out;
    out.precision(precision);
    out << value;
    if (std::stod(out.str()) == value) return out.str();
  }
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

bool contains(const std::vector<std::string>& list, const std::string& name) {
  return std::find(list.begin(), list.end(), name) != list.end();
}

}  // namespace

const std::vector<std::string>& detector_names() {
  static const std::vector<std::string> names = {"harris", "fast", "sift", "surf", "orb", "brisk", "akaze", "kaze"};
  return names;
}

std::vector<std::string> descriptor_names(const std::string& detector) {
  if (detector == "harris" || detector == "fast") return {"brief", "orb"};
  if (contains(detector_names(), detector)) return {detector};
  return {};
}

std::vector<std::string> known_parameters(const std::string& detector, const std::string& descriptor) {
  std::vector<std::string> keys;
  if (detector == "harris") keys = {"min_distance", "block", "k", "subpixel"};
  if (detector == "fast") keys = {"nms", "type"};
  if (detector == "sift") keys = {"edge", "sigma", "layers"};
  if (detector == "surf") keys = {"octaves", "layers", "step", "extended", "upright"};
  if (detector == "orb") keys = {"scale", "levels", "edge", "patch", "score"};
  if (detector == "brisk") keys = {"octaves", "pattern_scale"};
  if (detector == "akaze") keys = {"octaves", "layers"};
  if (detector == "kaze") keys = {"octaves", "layers", "extended", "upright"};
  if (descriptor == "brief") keys.insert(keys.end(), {"bits", "patch", "kernel_sigma", "oriented", "seed"});
  if (descriptor == "orb" && detector != "orb") keys.insert(keys.end(), {"patch"});
  return keys;
}

std::string FeatureConfig::effective_descriptor() const {
  if (!descriptor.empty()) return descriptor;
  const std::vector<std::string> names = descriptor_names(detector);
  return names.empty() ? std::string() : names.front();
}

double FeatureConfig::param(const std::string& key, double fallback) const {
  const auto it = params.find(key);
  return it == params.end() ? fallback : it->second;
}

void FeatureConfig::validate() const {
  if (!contains(detector_names(), detector)) {
    fail("unknown detector '" + detector + "' (harris, fast, sift, surf, orb, brisk, akaze, kaze)");
  }
  const std::vector<std::string> descriptors = descriptor_names(detector);
  const std::string used = effective_descriptor();
  if (!contains(descriptors, used)) {
    std::string allowed;
    for (const std::string& d : descriptors) allowed += (allowed.empty() ? "" : ", ") + d;
    fail("detector '" + detector + "' cannot be paired with descriptor '" + used + "' (" + allowed + ")");
  }
  const std::vector<std::string> keys = known_parameters(detector, used);
  for (const auto& [key, value] : params) {
    if (!contains(keys, key)) {
      std::string allowed;
      for (const std::string& k : keys) allowed += (allowed.empty() ? "" : ", ") + k;
      fail("'" + key + "' is not a parameter of " + detector + "+" + used + " (" +
           (allowed.empty() ? std::string("none") : allowed) + ")");
    }
    if (!std::isfinite(value)) fail("parameter '" + key + "' must be finite");
  }
  if (max_features < 0) fail("max must be >= 0 (0: no limit)");
  if (threshold && !std::isfinite(*threshold)) fail("threshold must be finite");
  if (num_threads < 1) fail("threads must be >= 1");
  if (tone_map) tone_map->validate();
}

std::string FeatureConfig::spec() const {
  std::string out = detector;
  if (!descriptor.empty()) out += "+" + descriptor;
  std::vector<std::string> items;
  items.push_back("max=" + std::to_string(max_features));
  if (threshold) items.push_back("threshold=" + format_number(*threshold));
  for (const auto& [key, value] : params) items.push_back(key + "=" + format_number(value));
  if (num_threads != 1) items.push_back("threads=" + std::to_string(num_threads));
  if (tone_map) {
    items.push_back("tone=" + to_string(tone_map->curve));
    items.push_back("tone_low=" + format_number(tone_map->low_percentile));
    items.push_back("tone_high=" + format_number(tone_map->high_percentile));
    items.push_back("tone_gamma=" + format_number(tone_map->gamma));
    items.push_back("tone_log_gain=" + format_number(tone_map->log_gain));
    items.push_back(std::string("clahe=") + (tone_map->clahe ? "1" : "0"));
    items.push_back("clahe_clip=" + format_number(tone_map->clahe_clip_limit));
    items.push_back("clahe_tiles=" + std::to_string(tone_map->clahe_tiles));
  }
  out += ":";
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? "," : "") + items[i];
  return out;
}

FeatureConfig parse_feature_config(const std::string& spec) {
  FeatureConfig config;
  const std::string text = trim(spec);
  const auto colon = text.find(':');
  const std::string head = trim(text.substr(0, colon));
  const std::string tail = colon == std::string::npos ? std::string() : text.substr(colon + 1);
  if (head.empty()) fail("empty detector name in '" + spec + "'");

  const auto plus = head.find('+');
  std::string detector = trim(head.substr(0, plus));
  std::string descriptor = plus == std::string::npos ? std::string() : trim(head.substr(plus + 1));
  std::transform(detector.begin(), detector.end(), detector.begin(), [](unsigned char c) { return std::tolower(c); });
  std::transform(descriptor.begin(), descriptor.end(), descriptor.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (plus != std::string::npos && descriptor.empty()) fail("empty descriptor name in '" + spec + "'");

  // Aliases: the study's names for SURF variants and BRIEF lengths.
  if (detector == "surf64") detector = "surf";
  if (detector == "surf128") {
    detector = "surf";
    config.params["extended"] = 1;
  }
  if (detector == "usurf" || detector == "usurf64" || detector == "usurf128") {
    if (detector == "usurf128") config.params["extended"] = 1;
    detector = "surf";
    config.params["upright"] = 1;
  }
  if (descriptor == "brief128" || descriptor == "brief256" || descriptor == "brief512") {
    config.params["bits"] = std::stod(descriptor.substr(5));
    descriptor = "brief";
  }
  config.detector = detector;
  config.descriptor = descriptor == detector ? std::string() : descriptor;

  std::optional<ToneMapOptions> tone;
  auto tone_options = [&]() -> ToneMapOptions& {
    if (!tone) tone = default_tone_map(detector);
    return *tone;
  };
  if (!trim(tail).empty()) {
    for (const std::string& item : split(tail, ',')) {
      const auto eq = item.find('=');
      if (eq == std::string::npos) fail("'" + item + "' is not key=value");
      const std::string key = trim(item.substr(0, eq));
      const std::string value = trim(item.substr(eq + 1));
      if (key.empty() || value.empty()) fail("'" + item + "' is not key=value");
      if (key == "tone") {
        tone_options().curve = tone_curve_from_string(value);
        continue;
      }
      const double number = parse_number(key, value);
      if (key == "max") {
        if (number < 0 || number != std::floor(number)) fail("max must be a whole number >= 0");
        config.max_features = static_cast<int>(number);
      } else if (key == "threshold") {
        config.threshold = number;
      } else if (key == "threads") {
        if (number < 1 || number != std::floor(number)) fail("threads must be a whole number >= 1");
        config.num_threads = static_cast<int>(number);
      } else if (key == "tone_low") {
        tone_options().low_percentile = number;
      } else if (key == "tone_high") {
        tone_options().high_percentile = number;
      } else if (key == "tone_gamma") {
        tone_options().gamma = number;
      } else if (key == "tone_log_gain") {
        tone_options().log_gain = number;
      } else if (key == "clahe") {
        tone_options().clahe = number != 0;
      } else if (key == "clahe_clip") {
        tone_options().clahe_clip_limit = number;
      } else if (key == "clahe_tiles") {
        tone_options().clahe_tiles = static_cast<int>(number);
      } else {
        config.params[key] = number;
      }
    }
  }
  config.tone_map = tone;
  config.validate();
  return config;
}

}  // namespace recal
