#include "text_format.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "recal/core/error.hpp"

namespace recal::cli {

std::string fixed(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, value);
  const std::string text = buffer;
  // -0.000 says nothing the reader needs; a value that rounds to zero is zero.
  return text.find_first_not_of("-0.") == std::string::npos ? text.substr(text[0] == '-' ? 1 : 0) : text;
}

std::string scientific(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*e", digits, value);
  return buffer;
}

std::string vector_text(const Eigen::Vector3d& v, int digits) {
  return "(" + fixed(v.x(), digits) + ", " + fixed(v.y(), digits) + ", " + fixed(v.z(), digits) + ")";
}

std::vector<double> numbers_from_text(const std::string& text, std::size_t count, const std::string& flag,
                                      const std::string& form) {
  std::vector<double> numbers;
  bool ok = true;
  for (std::size_t at = 0; ok && at < text.size();) {
    const std::size_t end = text.find_first_of(",; \t", at);
    const std::string token = text.substr(at, end == std::string::npos ? std::string::npos : end - at);
    at = end == std::string::npos ? text.size() : end + 1;
    if (token.empty()) continue;
    char* stop = nullptr;
    const double value = std::strtod(token.c_str(), &stop);
    ok = *stop == '\0' && std::isfinite(value);
    numbers.push_back(value);
  }
  if (!ok || numbers.size() != count) {
    static const char* const kWords[] = {"no", "one", "two", "three", "four"};
    const std::string how_many = count < 5 ? kWords[count] : std::to_string(count);
    throw Error(flag + " must be " + how_many + " finite numbers " + form + " (got '" + text + "')",
                ErrorKind::kUsage);
  }
  return numbers;
}

Eigen::Vector3d vector_from_text(const std::string& text, const std::string& flag, const std::string& form) {
  const std::vector<double> v = numbers_from_text(text, 3, flag, form);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

}  // namespace recal::cli
