#pragma once
// One capture of the sensor: depth, and the IR and colour images taken with it when the sensor has them.

#include <optional>
#include <string>

#include "recal/core/image.hpp"

namespace recal {

struct Frame {
  int index = 0;              ///< position in its recording
  double timestamp_s = 0.0;   ///< [s], 0 when unknown
  DepthImage depth;
  std::optional<IrImage> ir;
  std::optional<ColorImage> color;
};

/// What identifies a frame's content: "fnv1a64:" and 16 hex digits of the 64-bit FNV-1a hash of its size, depth
/// pixels and IR pixels (16-bit little-endian, row-major). Two frames with the same checksum hold the same depth and
/// IR; the colour image, index and timestamp do not count. Deterministic on every platform.
std::string frame_checksum(const Frame& frame);

}  // namespace recal
