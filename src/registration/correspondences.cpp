#include "recal/registration/engine/correspondences.hpp"

namespace recal {

std::size_t Correspondences::count_matched() const {
  std::size_t n = 0;
  for (std::uint32_t t : target) n += t != kNoMatch;
  return n;
}

}  // namespace recal
