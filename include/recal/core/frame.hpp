#pragma once
// One capture of the sensor: depth, and the IR and colour images taken with it when the sensor has them.

#include <optional>

#include "recal/core/image.hpp"

namespace recal {

struct Frame {
  int index = 0;              ///< position in its recording
  double timestamp_s = 0.0;   ///< [s], 0 when unknown
  DepthImage depth;
  std::optional<IrImage> ir;
  std::optional<ColorImage> color;
};

}  // namespace recal
