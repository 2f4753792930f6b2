#pragma once
// The last step shared by the PCD and PLY readers (internal to recal_io).

#include <cstddef>

#include "recal/core/point_cloud.hpp"

namespace recal::io_detail {

/// Organized (height > 1): marks points with a non-finite coordinate invalid and makes them NaN.
/// Unorganized: drops such points with their attributes; returns how many were dropped.
std::size_t finish_decoded_cloud(PointCloud& cloud);

/// The points a writer emits for a cloud that is unorganized but carries a validity mask: the valid ones.
PointCloud writable_cloud(const PointCloud& cloud, const char* context);

}  // namespace recal::io_detail
