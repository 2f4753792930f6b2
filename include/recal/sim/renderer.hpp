#pragma once
// Ray-casting renderer of the Kinect v2 depth and IR images.
//
// Every pixel is rendered along its own ray from the camera's RayTable, so the real lens distortion of the
// intrinsics is in the images exactly as a real device shows it (backprojecting with the same intrinsics recovers
// the surfaces). Primitives are intersected exactly; a per-tile list of the primitives whose projected bounds
// overlap the tile, sorted by their nearest depth, keeps a 512x424 frame within tens of milliseconds on one core.
// The sensor effects (noise, mixed pixels, invalid returns, IR shot noise, saturation) follow SensorModel.
//
// Thread-safety: render() is const and may run concurrently on one Renderer. Results do not depend on
// RenderOptions::num_threads: every pixel's noise comes from its own counter-based stream.

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "recal/core/frame.hpp"
#include "recal/core/image.hpp"
#include "recal/core/intrinsics.hpp"
#include "recal/core/ray_table.hpp"
#include "recal/sim/sensor_model.hpp"
#include "recal/sim/snapshot.hpp"

namespace recal::sim {

struct RenderOptions {
  std::uint64_t seed = 1;       ///< noise seed (the scenario's)
  std::uint64_t frame_key = 0;  ///< frames with different keys get independent noise
  int num_threads = 1;          ///< OpenMP threads; 0 = all available; results do not depend on it
  bool float_depth = false;     ///< fill RenderResult::depth_m
  bool true_depth = false;      ///< fill RenderResult::true_depth_m
  bool labels = false;          ///< fill RenderResult::group, object_id and mixed_mask
  double ir_gain_scale = 1.0;   ///< multiplies SensorModel::ir_gain (an IR gain or exposure change)
  double noise_scale = 1.0;     ///< multiplies SensorModel::noise_scale (extra axial noise)
};

struct RenderResult {
  Frame frame;             ///< raw depth (units of SensorModel::depth_step_m, invalid = SensorModel::invalid_depth)
                           ///< and 16-bit IR amplitude
  GrayImage people_mask;   ///< 255 where a person contributes to the pixel's measurement, else 0
  Image<float> depth_m;    ///< measured depth before quantisation [m], NaN where invalid (if asked for)
  Image<float> true_depth_m;  ///< exact z [m] of the first surface on the pixel-centre ray, NaN on a miss (if asked)
  Image<std::uint8_t> group;  ///< SurfaceGroup of the pixel-centre hit (if asked)
  Image<std::uint16_t> object_id;  ///< PlacedPrimitive::object_id of the pixel-centre hit (if asked)
  GrayImage mixed_mask;   ///< 255 where the measurement mixes surfaces at different depths (if labels asked)
};

class Renderer {
 public:
  explicit Renderer(const Intrinsics& intrinsics = Intrinsics::kinect_v2(), const SensorModel& sensor = {});

  const Intrinsics& intrinsics() const { return rays_.intrinsics(); }
  const SensorModel& sensor() const { return sensor_; }
  const RayTable& rays() const { return rays_; }

  /// Renders `scene` seen by a camera at T_room_camera (camera frame: x right, y down, z forward).
  RenderResult render(const SceneSnapshot& scene, const Eigen::Isometry3d& T_room_camera,
                      const RenderOptions& options = {}) const;

  /// Tile size [px] of the culling grid.
  static constexpr int kTile = 16;

 private:
  struct TileBounds {
    float x0, x1, y0, y1;  ///< range of x/z and y/z of the rays that may be cast in the tile
  };
  class FrameRender;  ///< the stages of one render() call (renderer.cpp)
  SensorModel sensor_;
  RayTable rays_;
  int tiles_x_ = 0, tiles_y_ = 0;
  std::vector<TileBounds> tile_bounds_;
};

}  // namespace recal::sim
