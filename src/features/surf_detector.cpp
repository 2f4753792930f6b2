// SURF's Fast-Hessian detector (Bay, Ess, Tuytelaars, Van Gool, CVIU 2008, sec. 3).

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "recal/features/features.hpp"
#include "surf_internal.hpp"

namespace recal::detail {
namespace {

// The relative weight of Dxy that balances the box approximation against the Gaussian kernels (eq. 4): the
// Frobenius-norm ratio |Lxy(1.2)| |Dyy(9)| / (|Lyy(1.2)| |Dxy(9)|) = 0.912... ~ 0.9.
constexpr float kDxyWeight = 0.9f;

// det(H_approx) and the sign of the trace over one octave's sampling grid, for one filter side.
struct ResponseLayer {
  int side = 0;    // L [px]
  int margin = 0;  // (L - 1) / 2: the filter fits where x, y >= margin and <= size - 1 - margin
  std::vector<float> det;
};

// Box-filter responses along one row of the sampling grid, for filter side L = 3 l (l odd): Dxx is three l-wide
// lobes (+1, -2, +1) of height 2l - 1 side by side, Dyy its transpose, Dxy four l x l lobes around a one-pixel
// cross (sec. 3.1, fig. 1). Every box sum is four integral-image lookups at fixed offsets from x, so the loop
// over x is a plain stream the compiler can vectorise.
template <int kStep>  // 0: any step (runtime `step`); 1: unit step, so the loads are contiguous
void hessian_row(const IntegralImage& ii, int y, int step, int c_begin, int c_end, int side, float* det) {
  const int l = side / 3;
  const int half = (side - 1) / 2;  // half the filter side
  const int lh = (l - 1) / 2;       // half a lobe
  const int* const base = ii.row(0);
  const std::ptrdiff_t stride = ii.stride();
  auto row = [&](int yy) { return base + static_cast<std::ptrdiff_t>(yy) * stride; };
  // Dxx: rows of the lobes [y - l + 1, y + l); Dyy: the three lobes' rows; Dxy: the four quadrants' rows.
  const int* const xx_top = row(y - l + 1);
  const int* const xx_bottom = row(y + l);
  const int* const yy_top = row(y - half);
  const int* const yy_bottom = row(y + half + 1);
  const int* const yy_mid_top = row(y - lh);
  const int* const yy_mid_bottom = row(y + lh + 1);
  const int* const xy_r0 = row(y - l);
  const int* const xy_r1 = row(y);
  const int* const xy_r2 = row(y + 1);
  const int* const xy_r3 = row(y + l + 1);
  // Normalised by the filter area so responses compare across scales (sec. 3.2).
  const float inv_area = 1.0f / static_cast<float>(side * side);
  const float w2 = kDxyWeight * kDxyWeight;
  for (int c = c_begin; c < c_end; ++c) {
    const int x = kStep == 1 ? c : c * step;
    // Dxx = (box over all three lobes) - 3 (middle lobe).
    const int dxx = (xx_bottom[x + half + 1] - xx_bottom[x - half] - xx_top[x + half + 1] + xx_top[x - half]) -
                    3 * (xx_bottom[x + lh + 1] - xx_bottom[x - lh] - xx_top[x + lh + 1] + xx_top[x - lh]);
    const int dyy = (yy_bottom[x + l] - yy_bottom[x - l + 1] - yy_top[x + l] + yy_top[x - l + 1]) -
                    3 * (yy_mid_bottom[x + l] - yy_mid_bottom[x - l + 1] - yy_mid_top[x + l] + yy_mid_top[x - l + 1]);
    // Dxy = top-left + bottom-right - top-right - bottom-left.
    const int dxy = (xy_r1[x] - xy_r1[x - l] - xy_r0[x] + xy_r0[x - l]) +
                    (xy_r3[x + l + 1] - xy_r3[x + 1] - xy_r2[x + l + 1] + xy_r2[x + 1]) -
                    (xy_r1[x + l + 1] - xy_r1[x + 1] - xy_r0[x + l + 1] + xy_r0[x + 1]) -
                    (xy_r3[x] - xy_r3[x - l] - xy_r2[x] + xy_r2[x - l]);
    const float fxx = static_cast<float>(dxx) * inv_area;
    const float fyy = static_cast<float>(dyy) * inv_area;
    const float fxy = static_cast<float>(dxy) * inv_area;
    det[c] = fxx * fyy - w2 * fxy * fxy;  // eq. (4)
  }
}

// Sign of the trace Dxx + Dyy (the Laplacian) at one position: +1 for a dark blob on bright ground. Evaluated only
// at keypoints, which keeps the response loop free of a second output.
std::int8_t laplacian_sign(const IntegralImage& ii, int x, int y, int side) {
  const int l = side / 3, half = (side - 1) / 2, lh = (l - 1) / 2;
  const int dxx = ii.box_unchecked(x - half, y - l + 1, x + half + 1, y + l) -
                  3 * ii.box_unchecked(x - lh, y - l + 1, x + lh + 1, y + l);
  const int dyy = ii.box_unchecked(x - l + 1, y - half, x + l, y + half + 1) -
                  3 * ii.box_unchecked(x - l + 1, y - lh, x + l, y + lh + 1);
  return dxx + dyy >= 0 ? 1 : -1;
}

// All layers of one octave in one parallel loop over (layer, row): one fork-join per octave, not per layer.
void compute_layers(const IntegralImage& ii, int step, int rows, int cols, std::vector<ResponseLayer>& layers,
                    int num_threads) {
  const std::size_t n = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  for (ResponseLayer& layer : layers) layer.det.assign(n, 0.0f);
  const int w = ii.width(), h = ii.height();
  const int tasks = static_cast<int>(layers.size()) * rows;
#pragma omp parallel for num_threads(num_threads) schedule(static) if (num_threads > 1)
  for (int task = 0; task < tasks; ++task) {
    ResponseLayer& layer = layers[static_cast<std::size_t>(task / rows)];
    const int r = task % rows, m = layer.margin;
    const int y = r * step;
    if (y < m || y > h - 1 - m) continue;
    // Grid columns where the filter fits: m <= c * step <= w - 1 - m.
    const int c_begin = (m + step - 1) / step;
    const int c_end = std::min(cols, (w - 1 - m) / step + 1);
    if (c_end <= c_begin) continue;
    float* row = layer.det.data() + static_cast<std::size_t>(r) * static_cast<std::size_t>(cols);
    if (step == 1) {
      hessian_row<1>(ii, y, step, c_begin, c_end, layer.side, row);
    } else {
      hessian_row<0>(ii, y, step, c_begin, c_end, layer.side, row);
    }
  }
}

}  // namespace

std::vector<cv::KeyPoint> surf_detect(const IntegralImage& ii, const cv::Mat& mask, const SurfOptions& options) {
  const int w = ii.width(), h = ii.height();
  const float threshold = static_cast<float>(options.hessian_threshold);
  std::vector<cv::KeyPoint> keypoints;

  for (int octave = 0; octave < options.octaves; ++octave) {
    const int step = options.initial_step << octave;
    const int rows = (h - 1) / step + 1, cols = (w - 1) / step + 1;
    const int side_step = 6 << octave;  // filter side increase between layers: 6, 12, 24, 48 (sec. 3.3)
    std::vector<ResponseLayer> layers(static_cast<std::size_t>(options.layers));
    for (int i = 0; i < options.layers; ++i) {
      ResponseLayer& layer = layers[static_cast<std::size_t>(i)];
      layer.side = 3 * ((2 << octave) * (i + 1) + 1);
      layer.margin = (layer.side - 1) / 2;
    }
    // Nothing of this octave fits when its largest filter does not (later octaves are larger still).
    if (2 * layers.back().margin + 2 * step >= std::min(w, h)) break;
    compute_layers(ii, step, rows, cols, layers, options.num_threads);

    auto at = [&](int i, int r, int c) {
      return layers[static_cast<std::size_t>(i)].det[static_cast<std::size_t>(r) * static_cast<std::size_t>(cols) +
                                                     static_cast<std::size_t>(c)];
    };
    // Maxima of the inner layers, one parallel loop over (layer, row); found[] keeps the order deterministic.
    const int inner = options.layers - 2;
    std::vector<std::vector<cv::KeyPoint>> found(static_cast<std::size_t>(inner * rows));
#pragma omp parallel for num_threads(options.num_threads) schedule(static) if (options.num_threads > 1)
    for (int task = 0; task < inner * rows; ++task) {
      const int i = 1 + task / rows, r = task % rows;
      // The neighbourhood in the next larger layer must lie where that filter fits.
      const int m = layers[static_cast<std::size_t>(i + 1)].margin;
      if (r < 1 || r >= rows - 1) continue;
      const int y = r * step;
      if (y - step < m || y + step > h - 1 - m) continue;
      for (int c = 1; c < cols - 1; ++c) {
        const int x = c * step;
        if (x - step < m || x + step > w - 1 - m) continue;
        const float v = at(i, r, c);
        if (v <= threshold) continue;
        // 3x3x3 non-maximum suppression (sec. 3.3).
        bool maximum = true;
        for (int di = -1; di <= 1 && maximum; ++di) {
          for (int dr = -1; dr <= 1 && maximum; ++dr) {
            for (int dc = -1; dc <= 1; ++dc) {
              if ((di | dr | dc) == 0) continue;
              if (at(i + di, r + dr, c + dc) >= v) {
                maximum = false;
                break;
              }
            }
          }
        }
        if (!maximum) continue;
        // Sub-sample refinement: fit a quadratic in (x, y, layer) to the 3x3x3 neighbourhood and step to its
        // extremum (Brown & Lowe 2002, eq. 6, as the paper prescribes): offset = -H^-1 g.
        const Eigen::Vector3d g(0.5 * (at(i, r, c + 1) - at(i, r, c - 1)), 0.5 * (at(i, r + 1, c) - at(i, r - 1, c)),
                                0.5 * (at(i + 1, r, c) - at(i - 1, r, c)));
        Eigen::Matrix3d H;
        H(0, 0) = at(i, r, c + 1) + at(i, r, c - 1) - 2.0 * v;
        H(1, 1) = at(i, r + 1, c) + at(i, r - 1, c) - 2.0 * v;
        H(2, 2) = at(i + 1, r, c) + at(i - 1, r, c) - 2.0 * v;
        H(0, 1) = H(1, 0) = 0.25 * (at(i, r + 1, c + 1) - at(i, r + 1, c - 1) - at(i, r - 1, c + 1) +
                                    at(i, r - 1, c - 1));
        H(0, 2) = H(2, 0) = 0.25 * (at(i + 1, r, c + 1) - at(i + 1, r, c - 1) - at(i - 1, r, c + 1) +
                                    at(i - 1, r, c - 1));
        H(1, 2) = H(2, 1) = 0.25 * (at(i + 1, r + 1, c) - at(i + 1, r - 1, c) - at(i - 1, r + 1, c) +
                                    at(i - 1, r - 1, c));
        const Eigen::FullPivLU<Eigen::Matrix3d> lu(H);
        if (!lu.isInvertible()) continue;
        const Eigen::Vector3d offset = -lu.solve(g);
        // Beyond one sample the quadratic is extrapolated outside the neighbourhood it was fitted to.
        if (!offset.allFinite() || offset.cwiseAbs().maxCoeff() >= 1.0) continue;
        const float kx = static_cast<float>((c + offset.x()) * step);
        const float ky = static_cast<float>((r + offset.y()) * step);
        if (!mask.empty()) {
          const int mx = std::clamp(static_cast<int>(std::lround(kx)), 0, w - 1);
          const int my = std::clamp(static_cast<int>(std::lround(ky)), 0, h - 1);
          if (mask.at<std::uint8_t>(my, mx) == 0) continue;
        }
        cv::KeyPoint kp;
        kp.pt = cv::Point2f(kx, ky);
        kp.size = static_cast<float>(layers[static_cast<std::size_t>(i)].side + offset.z() * side_step);
        kp.response = static_cast<float>(v + 0.5 * g.dot(offset));
        kp.angle = -1;
        kp.octave = octave;
        kp.class_id = laplacian_sign(ii, x, y, layers[static_cast<std::size_t>(i)].side);
        found[static_cast<std::size_t>(task)].push_back(kp);
      }
    }
    for (const auto& row : found) keypoints.insert(keypoints.end(), row.begin(), row.end());
  }

  const std::vector<int> order = strongest_indices(keypoints, options.max_features);
  std::vector<cv::KeyPoint> kept;
  kept.reserve(order.size());
  for (int index : order) kept.push_back(keypoints[static_cast<std::size_t>(index)]);
  return kept;
}

}  // namespace recal::detail
