#include "recal/registration/registration.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include "recal/core/error.hpp"
#include "recal/core/names.hpp"
#include "recal/geometry/filters.hpp"
#include "recal/registration/engine/kd_tree_associator.hpp"
#include "recal/registration/engine/plane_to_plane.hpp"
#include "recal/registration/engine/point_to_plane.hpp"
#include "recal/registration/engine/point_to_point.hpp"
#include "recal/registration/engine/projective_associator.hpp"
#include "recal/registration/engine/registration_loop.hpp"
#include "recal/registration/engine/symmetric_point_to_plane.hpp"

namespace recal {

std::string to_string(RegistrationMethod method) {
  switch (method) {
    case RegistrationMethod::kIcp: return "icp";
    case RegistrationMethod::kNicp: return "nicp";
    case RegistrationMethod::kGicp: return "gicp";
    case RegistrationMethod::kNdt: return "ndt";
    case RegistrationMethod::kSymmetric: return "symmetric";
  }
  return "unknown";
}

namespace {

constexpr RegistrationMethod kMethods[] = {RegistrationMethod::kIcp, RegistrationMethod::kNicp,
                                           RegistrationMethod::kGicp, RegistrationMethod::kNdt,
                                           RegistrationMethod::kSymmetric};
constexpr AssociationKind kAssociations[] = {AssociationKind::kKdTree, AssociationKind::kProjective};

}  // namespace

std::vector<std::string> registration_method_names() {
  std::vector<std::string> names;
  for (RegistrationMethod m : kMethods) names.push_back(to_string(m));
  return names;
}

RegistrationMethod parse_registration_method(const std::string& name) {
  for (RegistrationMethod m : kMethods) {
    if (name == to_string(m)) return m;
  }
  // The names the study's text and PCL use.
  if (name == "point_to_point") return RegistrationMethod::kIcp;
  if (name == "point_to_plane") return RegistrationMethod::kNicp;
  if (name == "plane_to_plane") return RegistrationMethod::kGicp;
  throw Error("unknown registration method '" + name + "' (" + join_names(registration_method_names()) + ")",
              ErrorKind::kUsage);
}

std::string to_string(AssociationKind kind) {
  switch (kind) {
    case AssociationKind::kKdTree: return "kdtree";
    case AssociationKind::kProjective: return "projective";
  }
  return "unknown";
}

std::vector<std::string> association_kind_names() {
  std::vector<std::string> names;
  for (AssociationKind k : kAssociations) names.push_back(to_string(k));
  return names;
}

AssociationKind parse_association_kind(const std::string& name) {
  for (AssociationKind k : kAssociations) {
    if (name == to_string(k)) return k;
  }
  throw Error("unknown association '" + name + "' (" + join_names(association_kind_names()) + ")", ErrorKind::kUsage);
}

void RegistrationSettings::validate() const {
  auto check = [](bool ok, const std::string& what) {
    if (!ok) throw Error("registration settings: " + what, ErrorKind::kUsage);
  };
  check(max_correspondence_distance_m > 0, "max_correspondence_distance_m must be positive");
  check(num_threads >= 1, "num_threads must be at least 1");
  check(association != AssociationKind::kProjective || target_intrinsics.has_value(),
        "projective association needs target_intrinsics");
  check(!rejection.target_view || target_intrinsics.has_value(), "the target view rejector needs target_intrinsics");
  check(projective_window_radius_px >= 0, "projective_window_radius_px must not be negative");
  check(!mutual || association == AssociationKind::kKdTree, "mutual matching needs kd-tree association");
  check(plane_epsilon > 0 && plane_epsilon <= 1, "plane_epsilon must be in (0, 1]");
  check(!ndt.divergence_extent_fraction || *ndt.divergence_extent_fraction > 0,
        "ndt.divergence_extent_fraction must be positive");
  check(!ndt.divergence_rotation_deg || *ndt.divergence_rotation_deg > 0, "ndt.divergence_rotation_deg must be positive");
  for (const ScheduleLevel& level : schedule) {
    check(level.pyramid_level >= 0 && level.pyramid_level <= 6, "pyramid_level must be in [0, 6]");
    check(!level.source_pyramid_level || (*level.source_pyramid_level >= 0 && *level.source_pyramid_level <= 6),
          "source_pyramid_level must be in [0, 6]");
    check(!level.max_correspondence_distance_m || *level.max_correspondence_distance_m > 0,
          "a level's max_correspondence_distance_m must be positive");
    check(!level.max_iterations || *level.max_iterations >= 1, "a level's max_iterations must be at least 1");
    check(!level.ndt_resolution_m || *level.ndt_resolution_m > 0, "a level's ndt_resolution_m must be positive");
    check(level.voxel_m >= 0, "a level's voxel_m must not be negative");
    check(level.voxel_m == 0 || association != AssociationKind::kProjective || method == RegistrationMethod::kNdt,
          "voxel levels make clouds unorganized: use pyramid levels with projective association");
  }
  make_robust_kernel(kernel);  // throws for an unknown name
  criteria.validate();
}

PointCloud subsample_grid(const PointCloud& organized, int step) {
  if (!organized.organized()) throw Error("subsample_grid: the cloud is not organized", ErrorKind::kUsage);
  if (step < 1) throw Error("subsample_grid: step must be at least 1", ErrorKind::kUsage);
  organized.check_consistent("subsample_grid");
  const std::size_t s = static_cast<std::size_t>(step);
  PointCloud out;
  out.width = (organized.width + s - 1) / s;
  out.height = (organized.height + s - 1) / s;
  // Every attribute the cloud has: pixel (u, v) of the result is pixel (s u, s v) of the input.
  auto take = [&](const auto& from, auto& to) {
    if (from.empty()) return;
    to.resize(out.width * out.height);
    auto* next = to.data();
    for (std::size_t v = 0; v < organized.height; v += s) {
      const auto* row = from.data() + v * organized.width;
      for (std::size_t u = 0; u < organized.width; u += s) *next++ = row[u];
    }
  };
  take(organized.points, out.points);
  take(organized.valid, out.valid);
  take(organized.normals, out.normals);
  take(organized.covariances, out.covariances);
  take(organized.intensities, out.intensities);
  take(organized.colors, out.colors);
  return out;
}

Intrinsics subsample_intrinsics(const Intrinsics& intrinsics, int step) {
  if (step < 1) throw Error("subsample_intrinsics: step must be at least 1", ErrorKind::kUsage);
  Intrinsics out = intrinsics;
  out.width = (intrinsics.width + step - 1) / step;
  out.height = (intrinsics.height + step - 1) / step;
  out.fx /= step;
  out.fy /= step;
  out.cx /= step;
  out.cy /= step;
  return out;
}

namespace {

// The pieces of one level, owned together (they reference the problem and each other).
struct LevelPieces {
  std::unique_ptr<NdtVoxelMap> voxels;
  std::unique_ptr<ResidualModel> model;
  std::unique_ptr<ResidualModel> geometry_model;
  std::unique_ptr<Associator> associator;
  std::vector<std::unique_ptr<Rejector>> rejectors;
  std::unique_ptr<RobustKernel> kernel;

  RegistrationPieces view(const KernelScale& scale) const {
    RegistrationPieces pieces;
    pieces.associator = associator.get();
    pieces.model = model.get();
    for (const auto& rejector : rejectors) pieces.rejectors.push_back(rejector.get());
    pieces.kernel = kernel.get();
    pieces.kernel_scale = scale;
    pieces.degeneracy_model = geometry_model ? geometry_model.get() : nullptr;
    return pieces;
  }
};

std::unique_ptr<ResidualModel> make_point_model(RegistrationMethod method) {
  switch (method) {
    case RegistrationMethod::kIcp: return std::make_unique<PointToPointModel>();
    case RegistrationMethod::kNicp: return std::make_unique<PointToPlaneModel>();
    case RegistrationMethod::kGicp: return std::make_unique<PlaneToPlaneModel>();
    case RegistrationMethod::kSymmetric: return std::make_unique<SymmetricPointToPlaneModel>();
    case RegistrationMethod::kNdt: break;
  }
  return nullptr;
}

ProblemAttributes attributes_for(const RegistrationSettings& settings, bool target_has_normals) {
  ProblemAttributes a;
  if (settings.method != RegistrationMethod::kNdt) a = make_point_model(settings.method)->attributes();
  a.plane_epsilon = settings.plane_epsilon;
  a.target_grid = settings.association == AssociationKind::kProjective && settings.method != RegistrationMethod::kNdt;
  // Target normals also serve the degeneracy report (point-to-plane information: point-to-point ICP's own H
  // constrains every translation by construction).
  if ((target_has_normals || settings.estimate_missing_normals) && settings.method != RegistrationMethod::kNdt) {
    a.target.normals = true;
  }
  if (settings.rejection.max_normal_angle_deg) {
    a.source.normals = true;
    a.target.normals = true;
  }
  return a;
}

LevelPieces make_level_pieces(const RegistrationSettings& settings, const ScheduleLevel& level,
                              const RegistrationProblem& problem, const std::optional<Intrinsics>& intrinsics,
                              std::shared_ptr<const ProjectiveTargetRows> projective_rows) {
  LevelPieces pieces;
  const double max_distance_m = level.max_correspondence_distance_m.value_or(settings.max_correspondence_distance_m);
  if (settings.method == RegistrationMethod::kNdt) {
    NdtOptions ndt = settings.ndt;
    if (level.ndt_resolution_m) ndt.resolution_m = *level.ndt_resolution_m;
    pieces.voxels = std::make_unique<NdtVoxelMap>(problem.target(), ndt);
    pieces.model = std::make_unique<NdtModel>(*pieces.voxels, ndt);
    pieces.associator = std::make_unique<NdtAssociator>(problem, *pieces.voxels, settings.ndt.search_neighbours);
    pieces.geometry_model = std::make_unique<NdtCellPlaneModel>(*pieces.voxels);
  } else {
    pieces.model = make_point_model(settings.method);
    if (settings.method != RegistrationMethod::kNicp && problem.target().has_normals()) {
      pieces.geometry_model = std::make_unique<PointToPlaneModel>();
    }
    if (settings.association == AssociationKind::kProjective) {
      ProjectiveAssociationOptions options;
      options.intrinsics = *intrinsics;
      options.T_camera_target = settings.T_camera_target;
      options.max_distance_m = max_distance_m;
      options.window_radius_px = settings.projective_window_radius_px;
      pieces.associator = std::make_unique<ProjectiveAssociator>(problem, options, std::move(projective_rows));
    } else {
      KdTreeAssociationOptions options;
      options.max_distance_m = max_distance_m;
      options.mutual = settings.mutual;
      pieces.associator = std::make_unique<KdTreeAssociator>(problem, options);
    }
  }
  const RejectionSettings& r = settings.rejection;
  if (r.max_distance_m) pieces.rejectors.push_back(std::make_unique<DistanceRejector>(*r.max_distance_m));
  if (r.median_factor) {
    pieces.rejectors.push_back(std::make_unique<MedianDistanceRejector>(*r.median_factor, r.median_min_distance_m));
  }
  if (r.one_to_one) {
    const std::size_t elements = pieces.voxels ? pieces.voxels->size() : problem.target().size();
    pieces.rejectors.push_back(std::make_unique<OneToOneRejector>(elements));
  }
  if (r.max_normal_angle_deg) {
    if (settings.method == RegistrationMethod::kNdt) {
      throw Error("registration settings: the normal angle rejector needs point pairs; NDT pairs points with voxels",
                  ErrorKind::kUsage);
    }
    pieces.rejectors.push_back(std::make_unique<NormalAngleRejector>(problem, *r.max_normal_angle_deg));
  }
  if (r.trimmed_keep_fraction) pieces.rejectors.push_back(std::make_unique<TrimmedRejector>(*r.trimmed_keep_fraction));
  if (r.target_view) {
    pieces.rejectors.push_back(std::make_unique<ViewRejector>(problem, *intrinsics, settings.T_camera_target));
  }
  pieces.kernel = make_robust_kernel(settings.kernel);
  return pieces;
}

// Diagonal of the bounding box of the usable elements [m]; a cloud with fewer than two distinct points gives the
// smallest positive bound, so the guard still stops a run that moves at all.
double extent_m(const RegistrationCloud& cloud) {
  Eigen::Array3d low = Eigen::Array3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Array3d high = -low;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.usable(i)) continue;
    const Eigen::Array3d p = cloud.point(i).array();
    low = low.min(p);
    high = high.max(p);
  }
  const double diagonal = (high - low).matrix().norm();
  return std::isfinite(diagonal) && diagonal > 0 ? diagonal : std::numeric_limits<double>::min();
}

// NdtOptions' default divergence guard, on the level's final estimate: it judges where a level ended, not the way
// there, which a bound checked at every step (the criteria's) would.
void apply_ndt_divergence_bound(const RegistrationSettings& settings, const RegistrationProblem& problem,
                                const Eigen::Isometry3d& level_initial, RegistrationResult& result) {
  const ConvergenceCriteria& c = settings.criteria;
  if (c.max_translation_from_initial_m || c.max_rotation_from_initial_deg) return;  // the user's bound rules
  if (result.status == RegistrationStatus::kDiverged ||
      result.status == RegistrationStatus::kTooFewCorrespondences) {
    return;
  }
  const NdtOptions& ndt = settings.ndt;
  // Rotation is frame-independent; the translation is that of the source centroid, as the criteria measure it.
  const double rotated_deg = rad_to_deg(rotation_distance_rad(result.T_target_source, level_initial));
  const Eigen::Vector3d centroid = problem.source().centre;
  const double moved_m = (result.T_target_source * centroid - level_initial * centroid).norm();
  if ((ndt.divergence_rotation_deg && rotated_deg > *ndt.divergence_rotation_deg) ||
      (ndt.divergence_extent_fraction && moved_m > *ndt.divergence_extent_fraction * extent_m(problem.source()))) {
    result.status = RegistrationStatus::kDiverged;
    result.criterion = StopCriterion::kAbsoluteTransformation;
  }
}

int pyramid_of(const ScheduleLevel& level, bool is_target) {
  return is_target ? level.pyramid_level : level.source_pyramid_level.value_or(level.pyramid_level);
}

// The cloud a level works on: subsampled (pyramid), downsampled (voxel) and with normals estimated as needed.
// `input` is the cloud at pyramid level `input_level` (<= the level's; 0: as given). Returns `input` itself when
// nothing had to change, else `storage`. An unorganized source is used whole on pyramid levels (only the target's
// grid is needed).
const PointCloud& level_cloud(const PointCloud& input, int input_level, bool is_target, const ScheduleLevel& level,
                              const RegistrationSettings& settings, const CloudAttributes& needs, PointCloud& storage) {
  const PointCloud* cloud = &input;
  const int pyramid = pyramid_of(level, is_target);
  if (pyramid > input_level && (input.organized() || is_target)) {
    if (!input.organized()) {
      throw Error("registration settings: pyramid levels need an organized target", ErrorKind::kUsage);
    }
    storage = subsample_grid(input, 1 << (pyramid - input_level));
    cloud = &storage;
  }
  if (level.voxel_m > 0) {
    storage = voxel_grid(*cloud, static_cast<float>(level.voxel_m));
    cloud = &storage;
  }
  const bool wants_normals = needs.normals || needs.covariances;
  const bool has_what_it_needs = needs.covariances && !needs.normals ? (cloud->has_covariances() || cloud->has_normals())
                                                                     : cloud->has_normals();
  if (wants_normals && !has_what_it_needs && !cloud->empty() && settings.estimate_missing_normals) {
    if (cloud != &storage) storage = *cloud;
    estimate_normals(storage, settings.normals);
    cloud = &storage;
  }
  return *cloud;
}


std::vector<ScheduleLevel> levels_of(const RegistrationSettings& settings) {
  return settings.schedule.empty() ? std::vector<ScheduleLevel>{ScheduleLevel{}} : settings.schedule;
}

bool same_attributes(const ProblemAttributes& a, const ProblemAttributes& b) {
  return a.source.normals == b.source.normals && a.source.covariances == b.source.covariances &&
         a.target.normals == b.target.normals && a.target.covariances == b.target.covariances &&
         a.target_grid == b.target_grid && a.plane_epsilon == b.plane_epsilon;
}

}  // namespace

PreparedTarget::PreparedTarget(const PointCloud& target, const RegistrationSettings& settings)
    : method_(settings.method),
      association_(settings.association),
      target_normals_(target.has_normals()),
      attributes_(attributes_for(settings, target_normals_)) {
  settings.validate();
  const ProblemAttributes& attributes = attributes_;
  for (const ScheduleLevel& level : levels_of(settings)) {
    const std::pair<int, double> key(level.pyramid_level, level.voxel_m);
    // Levels that see the target alike share its cloud.
    std::size_t same = 0;
    while (same < level_keys_.size() && level_keys_[same] != key) ++same;
    level_keys_.push_back(key);
    if (same < levels_.size()) {
      levels_.push_back(levels_[same]);
      projective_rows_.push_back(projective_rows_[same]);
      continue;
    }
    PointCloud storage;
    const PointCloud& level_target = level_cloud(target, 0, true, level, settings, attributes.target, storage);
    levels_.push_back(RegistrationProblem::make_target(level_target, attributes));
    const bool projective = association_ == AssociationKind::kProjective && method_ != RegistrationMethod::kNdt &&
                            levels_.back()->grid();
    projective_rows_.push_back(
        projective ? std::make_shared<const ProjectiveTargetRows>(levels_.back(), settings.T_camera_target) : nullptr);
  }
}

bool PreparedTarget::fits(const RegistrationSettings& settings) const {
  if (settings.method != method_ || settings.association != association_ ||
      !same_attributes(attributes_for(settings, target_normals_), attributes_)) {
    return false;
  }
  const std::vector<ScheduleLevel> levels = levels_of(settings);
  if (levels.size() > level_keys_.size()) return false;
  for (std::size_t k = 0; k < levels.size(); ++k) {
    if (level_keys_[k] != std::make_pair(levels[k].pyramid_level, levels[k].voxel_m)) return false;
  }
  return true;
}

RegistrationResult register_clouds(const PointCloud& source, const PointCloud& target,
                                   const RegistrationSettings& settings,
                                   const Eigen::Isometry3d& initial_T_target_source) {
  const auto start = std::chrono::steady_clock::now();
  RegistrationResult result =
      register_clouds(source, PreparedTarget(target, settings), settings, initial_T_target_source);
  result.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

RegistrationResult register_clouds(const PointCloud& source, const PreparedTarget& target,
                                   const RegistrationSettings& settings,
                                   const Eigen::Isometry3d& initial_T_target_source) {
  settings.validate();
  if (!target.fits(settings)) {
    throw Error("registration: the prepared target was made for another method, association or schedule",
                ErrorKind::kUsage);
  }
  const auto start = std::chrono::steady_clock::now();
  const std::vector<ScheduleLevel> levels = levels_of(settings);

  // The source's pyramid levels are subsampled from the finest one the schedule uses, built once: a subsampled grid
  // subsampled again is the same cloud (pixel (a b u, a b v) of the input), and the full-resolution frame is read
  // once instead of once per level.
  int base_level = 0;
  PointCloud base_storage;
  if (source.organized()) {
    int finest = std::numeric_limits<int>::max();
    for (const ScheduleLevel& level : levels) {
      if (pyramid_of(level, false) > 0) finest = std::min(finest, pyramid_of(level, false));
    }
    if (finest != std::numeric_limits<int>::max()) {
      base_storage = subsample_grid(source, 1 << finest);
      if (base_storage.organized()) base_level = finest;  // a grid of one row cannot be subsampled further
    }
  }

  RegistrationResult result;
  Eigen::Isometry3d T = initial_T_target_source;
  int iterations = 0;
  std::vector<IterationRecord> trace;
  for (std::size_t k = 0; k < levels.size(); ++k) {
    const ScheduleLevel& level = levels[k];
    const ProblemAttributes attributes = attributes_for(settings, target.target_has_normals());
    std::optional<Intrinsics> intrinsics = settings.target_intrinsics;
    if (level.pyramid_level > 0 && intrinsics) intrinsics = subsample_intrinsics(*intrinsics, 1 << level.pyramid_level);
    PointCloud source_storage;
    const bool from_base = base_level > 0 && pyramid_of(level, false) >= base_level;
    const PointCloud& level_source = level_cloud(from_base ? base_storage : source, from_base ? base_level : 0, false,
                                                 level, settings, attributes.source, source_storage);
    const RegistrationProblem problem(level_source, target.level(k), attributes);
    const LevelPieces pieces = make_level_pieces(settings, level, problem, intrinsics, target.projective_rows(k));

    LoopSettings loop;
    loop.criteria = settings.criteria;
    if (level.max_iterations) loop.criteria.max_iterations = *level.max_iterations;
    loop.min_correspondences = settings.min_correspondences;
    loop.degeneracy_threshold = settings.degeneracy_threshold;
    loop.num_threads = settings.num_threads;
    loop.min_points_per_thread = settings.min_points_per_thread;
    loop.keep_trace = settings.keep_trace;
    loop.level = static_cast<int>(k);
    result = run_registration_loop(problem, pieces.view(settings.kernel_scale), T, loop);
    if (settings.method == RegistrationMethod::kNdt) apply_ndt_divergence_bound(settings, problem, T, result);
    iterations += result.iterations;
    trace.insert(trace.end(), result.trace.begin(), result.trace.end());
    T = result.T_target_source;
    // A level that lost its pairs or left the bound leaves nothing for finer levels to refine.
    if (result.status == RegistrationStatus::kDiverged ||
        result.status == RegistrationStatus::kTooFewCorrespondences) {
      break;
    }
  }
  result.iterations = iterations;
  result.trace = std::move(trace);
  result.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace recal
