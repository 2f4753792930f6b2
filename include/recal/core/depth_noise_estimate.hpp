#pragma once
// How noisy is a depth frame, measured against the calibration's noise model: the yardstick of the verdict when a
// sensor is noisier than its calibration states (an ageing unit, a warmer cell, a replacement camera).
//
// Along sampled rows, the second difference s = z(u-1) - 2 z(u) + z(u+1) of three valid neighbours removes the
// surface (a plane's depth is nearly linear over three pixels: its curvature term 2 (dz/du)^2 / z stays below
// 0.03 mm even on the floor at 2 m) and leaves the noise, with variance 6 sigma^2 for independent pixels. So
// |s| / (sqrt(6) sigma_model(z)) follows |N(0, k^2)|, k the sensor's noise in units of the model. The median of
// that ratio over the frame, divided by 0.6745 (the median of |N(0, 1)|), is a first robust estimate of k; the mean
// of the ratios below 4 such k, divided by sqrt(2 / pi) (the mean of |N(0, 1)|), is the estimate returned: depth
// edges and mixed pixels fall beyond the cut, and the mean stays unbiased where whole-millimetre depth makes the
// ratios discrete. Triples with a step of more than 20 model sigmas between neighbours are skipped as edges.
//
// Quantised depth (structured light's disparity steps) makes many s exactly 0 and the estimate low, and spatially
// smoothed depth lowers it too: callers use it to widen tolerances only, never to narrow them.

#include "recal/core/calibration.hpp"
#include "recal/core/image.hpp"

namespace recal {

/// The measured noise of `depth` in units of calibration.depth_noise (1: as the model says), from every
/// `row_stride`-th row and every second column (about 6,500 triples of a 512 x 424 frame); 0 when fewer than 500
/// triples were usable.
double measured_noise_scale(const DepthImage& depth, const Calibration& calibration, int row_stride = 16);

}  // namespace recal
