#pragma once
// The message of the recal::Error a call throws, for tests that check what a user is told.

#include <functional>
#include <string>

#include "recal/core/error.hpp"

namespace recal::testing {

/// what() of the recal::Error that `f` throws, or "" when it throws none.
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace recal::testing
