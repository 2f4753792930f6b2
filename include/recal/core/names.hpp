#pragma once
// The names of an enumeration's values, listed for people: "a, b, c" in error messages and --help.
// Thread-safety: a pure function.

#include <string>
#include <vector>

namespace recal {

inline std::string join_names(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace recal
