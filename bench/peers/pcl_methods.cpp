// PCL 1.13's registration classes in the peer comparison, configured as close to recal's settings as their APIs
// allow (docs/PEERS.md lists every difference). PCL's registration classes are single-threaded.
//
// Timed: constructing the registration object, setting its inputs (NDT builds its voxel Gaussians in
// setInputTarget; the k-d trees are built inside align) and align(). Not timed: converting the clouds into PCL
// types and copying the covariances.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/ndt.h>

#include <cmath>

#include "peer_method.hpp"
#include "recal/core/pose.hpp"

namespace recal::peers {
namespace {

// PCL keeps the iteration count of ICP and GICP protected; a thin subclass reads it.
template <typename Registration>
class Counted : public Registration {
 public:
  int iterations() const { return this->nr_iterations_; }
};

template <typename Point>
typename pcl::PointCloud<Point>::Ptr to_pcl(const PointCloud& cloud) {
  auto out = pcl::make_shared<pcl::PointCloud<Point>>();
  out->resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    Point& p = (*out)[i];
    p.x = cloud.points[i].x();
    p.y = cloud.points[i].y();
    p.z = cloud.points[i].z();
    if constexpr (std::is_same_v<Point, pcl::PointNormal>) {
      p.normal_x = cloud.normals[i].x();
      p.normal_y = cloud.normals[i].y();
      p.normal_z = cloud.normals[i].z();
      p.curvature = 0;
    }
  }
  return out;
}

Eigen::Isometry3d to_pose(const Eigen::Matrix4f& M) {
  // Single-precision PCL results can be a few 1e-7 away from orthonormal: project onto the rotations.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = nearest_rotation(M.topLeftCorner<3, 3>().cast<double>());
  T.translation() = M.topRightCorner<3, 1>().cast<double>();
  return T;
}

// The settings every PCL ICP variant shares. Fixed budget: the transformation test needs an exact identity update
// and the absolute MSE-change test (default 1e-12 m^2) is switched off, so only the iteration count ends the run.
// Otherwise: squared translation epsilon and the cosine of the rotation epsilon of one update, PCL's own
// MSE-change test left at its default.
template <typename Icp>
void configure_icp(Icp& icp, const PeerCase& peer_case, const RunBudget& budget) {
  icp.setMaxCorrespondenceDistance(peer_case.max_correspondence_distance_m);
  icp.setMaximumIterations(budget.max_iterations);
  if (budget.fixed) {
    icp.setTransformationEpsilon(0.0);
    icp.getConvergeCriteria()->setAbsoluteMSE(0.0);
  } else {
    icp.setTransformationEpsilon(budget.translation_epsilon_m * budget.translation_epsilon_m);
    icp.setTransformationRotationEpsilon(std::cos(deg_to_rad(budget.rotation_epsilon_deg)));
  }
}

template <typename Point>
using CloudPtr = typename pcl::PointCloud<Point>::Ptr;

// Sets the inputs, calls `after_inputs` (GICP hands in its covariances there: setting an input resets them), runs
// align() from the case's initial guess and stops the timer. The aligned copy PCL writes is part of the call.
template <typename Point, typename Registration, typename AfterInputs>
PeerRun timed_align(const CallTimer& timer, Registration& registration, const CloudPtr<Point>& source,
                    const CloudPtr<Point>& target, const PeerCase& peer_case, AfterInputs&& after_inputs) {
  registration.setInputSource(source);
  registration.setInputTarget(target);
  after_inputs();
  pcl::PointCloud<Point> aligned;
  registration.align(aligned, peer_case.initial_T_target_source.matrix().cast<float>());
  PeerRun run;
  run.T_target_source = to_pose(registration.getFinalTransformation());
  timer.stop(run);
  return run;
}

template <typename Point, typename Registration>
PeerRun timed_align(const CallTimer& timer, Registration& registration, const CloudPtr<Point>& source,
                    const CloudPtr<Point>& target, const PeerCase& peer_case) {
  return timed_align<Point>(timer, registration, source, target, peer_case, [] {});
}

// A PCL method on clouds of `Point` (converted once per case, not timed).
template <typename Point>
class PclMethod : public PeerMethod {
 public:
  std::string library() const override { return "PCL"; }
  void prepare(const PeerCase& peer_case) override {
    source_ = to_pcl<Point>(peer_case.source);
    target_ = to_pcl<Point>(peer_case.target);
  }

 protected:
  CloudPtr<Point> source_, target_;
};

class PclIcp final : public PclMethod<pcl::PointXYZ> {
 public:
  std::string name() const override { return "IterativeClosestPoint"; }
  std::string counterpart() const override { return "icp"; }
  PeerRun run(const PeerCase& peer_case, const RunBudget& budget) override {
    const CallTimer timer;
    Counted<pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>> icp;
    configure_icp(icp, peer_case, budget);
    PeerRun run = timed_align<pcl::PointXYZ>(timer, icp, source_, target_, peer_case);
    run.iterations = icp.iterations();
    return run;
  }
};

// Point-to-plane (TransformationEstimationPointToPlaneLLS, target normals) or, with `symmetric`, Rusinkiewicz's
// symmetric objective (TransformationEstimationSymmetricPointToPlaneLLS, normals of both clouds).
class PclIcpWithNormals final : public PclMethod<pcl::PointNormal> {
 public:
  explicit PclIcpWithNormals(bool symmetric) : symmetric_(symmetric) {}
  std::string name() const override {
    return symmetric_ ? "IterativeClosestPointWithNormals (symmetric objective)" : "IterativeClosestPointWithNormals";
  }
  std::string counterpart() const override { return symmetric_ ? "symmetric" : "nicp"; }
  PeerRun run(const PeerCase& peer_case, const RunBudget& budget) override {
    const CallTimer timer;
    Counted<pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal>> icp;
    icp.setUseSymmetricObjective(symmetric_);
    configure_icp(icp, peer_case, budget);
    PeerRun run = timed_align<pcl::PointNormal>(timer, icp, source_, target_, peer_case);
    run.iterations = icp.iterations();
    return run;
  }

 private:
  bool symmetric_;
};

// GICP with the case's covariances handed in (so PCL does not estimate its own). PCL's outer loop stops when no
// rotation entry of the pose changes by more than its rotation epsilon and no translation entry by more than its
// transformation epsilon (unsquared, unlike PCL's ICP); each outer iteration runs up to 20 BFGS steps (PCL default).
class PclGicp final : public PclMethod<pcl::PointXYZ> {
 public:
  using Gicp = Counted<pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>>;
  std::string name() const override { return "GeneralizedIterativeClosestPoint"; }
  std::string counterpart() const override { return "gicp"; }
  void prepare(const PeerCase& peer_case) override {
    PclMethod::prepare(peer_case);
    source_covariances_ = covariances(peer_case.source);
    target_covariances_ = covariances(peer_case.target);
  }
  PeerRun run(const PeerCase& peer_case, const RunBudget& budget) override {
    // PCL takes the covariances by non-const pointer: hand it fresh copies (not timed).
    auto source_covariances = pcl::make_shared<Gicp::MatricesVector>(source_covariances_);
    auto target_covariances = pcl::make_shared<Gicp::MatricesVector>(target_covariances_);
    const CallTimer timer;
    Gicp gicp;
    gicp.setMaxCorrespondenceDistance(peer_case.max_correspondence_distance_m);
    gicp.setMaximumIterations(budget.max_iterations);
    if (budget.fixed) {
      // An epsilon of 0 makes every changed entry count as infinitely large: only the iteration count stops it.
      gicp.setTransformationEpsilon(0.0);
      gicp.setRotationEpsilon(0.0);
    } else {
      gicp.setTransformationEpsilon(budget.translation_epsilon_m);
      gicp.setRotationEpsilon(deg_to_rad(budget.rotation_epsilon_deg));
    }
    PeerRun run = timed_align<pcl::PointXYZ>(timer, gicp, source_, target_, peer_case, [&] {
      gicp.setSourceCovariances(source_covariances);
      gicp.setTargetCovariances(target_covariances);
    });
    run.iterations = gicp.iterations();
    return run;
  }

 private:
  static Gicp::MatricesVector covariances(const PointCloud& cloud) {
    Gicp::MatricesVector out(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) out[i] = cloud.covariances[i].cast<double>();
    return out;
  }
  Gicp::MatricesVector source_covariances_, target_covariances_;
};

// NDT (Magnusson 2009) with More-Thuente line search. Each point is scored against every target cell centroid within
// one resolution (a k-d tree radius search), not only the cell it falls in. The voxel Gaussians are built in
// setInputTarget, inside the timed call.
class PclNdt final : public PclMethod<pcl::PointXYZ> {
 public:
  std::string name() const override { return "NormalDistributionsTransform"; }
  std::string counterpart() const override { return "ndt"; }
  PeerRun run(const PeerCase& peer_case, const RunBudget& budget) override {
    const CallTimer timer;
    pcl::NormalDistributionsTransform<pcl::PointXYZ, pcl::PointXYZ> ndt;
    ndt.setMinPointPerVoxel(6);  // PCL's default, set before the resolution as its documentation asks
    ndt.setResolution(static_cast<float>(peer_case.ndt_resolution_m));
    ndt.setStepSize(0.1);
    ndt.setOulierRatio(0.55);  // (sic) PCL 1.13 spells it so
    ndt.setMaximumIterations(budget.max_iterations);
    if (budget.fixed) {
      ndt.setTransformationEpsilon(0.0);
      ndt.setTransformationRotationEpsilon(0.0);
    } else {
      ndt.setTransformationEpsilon(budget.translation_epsilon_m * budget.translation_epsilon_m);
      ndt.setTransformationRotationEpsilon(std::cos(deg_to_rad(budget.rotation_epsilon_deg)));
    }
    PeerRun run = timed_align<pcl::PointXYZ>(timer, ndt, source_, target_, peer_case);
    run.iterations = ndt.getFinalNumIteration();
    return run;
  }
};

}  // namespace

PeerMethods make_pcl_methods() {
  PeerMethods methods;
  methods.push_back(std::make_unique<PclIcp>());
  methods.push_back(std::make_unique<PclIcpWithNormals>(false));
  methods.push_back(std::make_unique<PclGicp>());
  methods.push_back(std::make_unique<PclNdt>());
  methods.push_back(std::make_unique<PclIcpWithNormals>(true));
  return methods;
}

}  // namespace recal::peers
