#include "recal/core/error.hpp"

namespace recal {

Error::Error(const std::string& what, ErrorKind kind) : std::runtime_error("[recal] " + what), kind_(kind) {}

Error::Error(const std::string& file, const std::string& what, ErrorKind kind)
    : std::runtime_error("[recal] " + file + ": " + what), kind_(kind), file_(file) {}

}  // namespace recal
