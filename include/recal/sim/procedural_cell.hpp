#pragma once
// Procedurally generated work cells: an evaluation corpus beyond the built-in scenes, in families.
//
//   work-cell   benches of random size and height with 0-15 loose objects (boxes, cylinders standing or lying,
//               bins, trays, balls, sheets; flat, medium and tall), a shelf and a pegboard at the back or not, a
//               back wall, a side wall and a cabinet or not, 0-2 people at the bench, and a camera 0.6-2.5 m above
//               the floor tilted from 20 degrees below horizontal to straight down, looking at the bench from the
//               front or up to 40 degrees to a side.
//   degenerate cells, whose geometry leaves directions free by construction (listed in the cell), with every
//   surface plain (uniform IR albedo) so that no texture pins them either:
//     flat-table  a bare table top larger than the view fills every pixel: no edge in sight (free: translation in
//                 the table plane, rotation about its normal);
//     floor-only  nothing but a floor within the sensor's range; the floor is the bench frame's top at floor level,
//                 so the workspace box covers it (free: as flat-table);
//     extrusion   a 10 m straight profile (channel, rail, steps or pipes) on a 10 m bench, seen across, neither end
//                 in view (free: translation along the profile, world x).
//
// Each cell is a recal-scene/1 description (scene_json, which `recal simulate --scene FILE` renders) and the Scene
// parsed from it, so the renderer and the scenario machinery take it unchanged. Frames and units are those of
// scene.hpp: world = bench frame (z = 0 at the table top, x along the bench), metres, radians. In every cell the
// camera's optical axis meets the bench top 0.7-2.5 m away (well inside the Kinect v2's 0.5-4.5 m; what lies
// beyond the bench may be out of range, as in a real cell), no object on it comes within 0.6 m of the camera, and the
// workspace box (Scene::workspace_world) is the bench top and what stands on it.
//
// Determinism: a cell is a pure function of (family, seed); a rearrangement of (cell, seed); cell_scenario of its
// arguments (any num_threads).

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "recal/sim/motion.hpp"
#include "recal/sim/scenario.hpp"
#include "recal/sim/scene.hpp"

namespace recal::sim {

enum class CellFamily { kWorkCell, kFlatTable, kFloorOnly, kExtrusion };

/// "work-cell", "flat-table", "floor-only", "extrusion".
std::string to_string(CellFamily family);
/// Inverse of to_string; throws recal::Error (kUsage) listing the names.
CellFamily cell_family_from_string(std::string_view name);
std::vector<CellFamily> cell_families();

struct ProceduralCell {
  CellFamily family = CellFamily::kWorkCell;
  std::uint64_t seed = 0;
  std::string label;             ///< "work-cell", or "degenerate:" + the family name
  bool degenerate = false;       ///< the geometry leaves directions free by construction
  std::string description;       ///< one line: what was drawn
  double camera_height_m = 0.0;  ///< camera centre above the floor
  double camera_tilt_rad = 0.0;  ///< optical axis below horizontal (pi/2: straight down)
  double bench_height_m = 0.0;   ///< floor to table top (0 for floor-only: the floor is the top)
  int objects = 0;               ///< loose objects on the bench (the ones rearrange_bench may move)
  bool shelf = false, pegboard = false, back_wall = false;
  int people = 0;  ///< people standing at the bench
  /// Unit directions in the world frame that the geometry cannot pin down: translations along them, rotations
  /// about them (through the bench origin). Empty for work cells.
  std::vector<Eigen::Vector3d> free_translations_world;
  std::vector<Eigen::Vector3d> free_rotations_world;
  nlohmann::json scene_json;  ///< the recal-scene/1 description
  Scene scene;                ///< scene_from_json(scene_json)

  /// The facts above as JSON (for reports and ground_truth.json's scenario), without scene_json.
  nlohmann::json facts() const;
};

/// A cell of `family` from `seed`.
ProceduralCell procedural_cell(CellFamily family, std::uint64_t seed);

/// The bench of a work cell after someone worked at it: loose objects moved (nudged or put elsewhere), removed and
/// added; room, table, shelf, pegboard, people and camera unchanged. Object names of the cell are kept, added ones
/// are new ("item-added-K").
struct BenchRearrangement {
  std::vector<std::string> moved, added, removed;  ///< object names
  std::string description;                         ///< one line
  nlohmann::json scene_json;
  Scene scene;
};

/// Rearranges a work cell's bench (1-3 objects moved, 0-2 removed, 0-2 added; 1-3 added on an empty bench).
/// Throws recal::Error (kUsage) for a degenerate cell, which has no loose objects by construction.
BenchRearrangement rearrange_bench(const ProceduralCell& cell, std::uint64_t seed);

/// A bench pushed along the floor: up to 20 cm in a uniform direction and up to 10 deg about the vertical, from
/// `seed` (CellEvents::bench_motion).
Motion random_bench_shift(std::uint64_t seed);

/// What happens between the reference and the current recording of a cell.
struct CellEvents {
  std::uint64_t seed = 1;  ///< sensor noise and people's motion
  int frames = 1;          ///< frames per recording
  Motion camera_motion;    ///< camera bump: translation in room axes, rotation about the camera centre
  Motion bench_motion;     ///< bench shift: translation in room axes, rotation about the bench origin
  std::optional<BenchRearrangement> rearrangement;  ///< the bench as the current recording sees it
  bool people_reference = true;                     ///< the cell's people (if any) in view in the reference recording
  bool people_current = true;
};

/// The cell's reference and current recordings with ground truth (run_scenario with the cell's scene, and the
/// rearranged scene for the current recording). T_reference_current is the camera's true motion in the world
/// (bench) frame: against the room and the bench for a camera bump, against the bench for a bench shift. The
/// calibration holds the cell's workspace box. settings["cell"] holds facts() and the rearrangement.
ScenarioResult cell_scenario(const ProceduralCell& cell, const CellEvents& events,
                             const SimulationOptions& options = {});

}  // namespace recal::sim
