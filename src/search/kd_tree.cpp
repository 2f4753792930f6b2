#include "recal/search/kd_tree.hpp"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>

namespace recal {

namespace {

// nanoflann's dataset interface over the compact copy of the points.
struct PointArray {
  std::vector<Eigen::Vector3f> points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[i][static_cast<Eigen::Index>(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using Index = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointArray>, PointArray, 3,
                                                  std::uint32_t>;

// Collects radius hits straight into recal::Neighbor, without nanoflann's pair vector.
class RadiusCollector {
 public:
  using DistanceType = float;
  using IndexType = std::uint32_t;
  RadiusCollector(float radius_sq, std::vector<Neighbor>& out) : radius_sq_(radius_sq), out_(out) {}
  void init() { out_.clear(); }
  void clear() { out_.clear(); }
  std::size_t size() const { return out_.size(); }
  bool full() const { return true; }
  bool addPoint(float distance_sq, std::uint32_t index) {
    if (distance_sq < radius_sq_) out_.push_back({index, distance_sq});
    return true;
  }
  float worstDist() const { return radius_sq_; }

 private:
  float radius_sq_;
  std::vector<Neighbor>& out_;
};

}  // namespace

struct KdTree::Impl {
  PointArray data;
  std::vector<std::uint32_t> original_index;  // data.points[i] came from cloud index original_index[i]
  std::unique_ptr<Index> index;

  void build(int leaf_size) {
    if (data.points.empty()) return;
    index = std::make_unique<Index>(3, data, nanoflann::KDTreeSingleIndexAdaptorParams(
                                                 static_cast<std::size_t>(std::max(1, leaf_size))));
    index->buildIndex();
  }
};

KdTree::KdTree() : impl_(std::make_unique<Impl>()) {}

KdTree::KdTree(const PointCloud& cloud, int leaf_size) : impl_(std::make_unique<Impl>()) {
  impl_->data.points.reserve(cloud.size());
  impl_->original_index.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.is_valid(i) && cloud.points[i].allFinite()) {
      impl_->data.points.push_back(cloud.points[i]);
      impl_->original_index.push_back(static_cast<std::uint32_t>(i));
    }
  }
  impl_->build(leaf_size);
}

KdTree::KdTree(const std::vector<Eigen::Vector3f>& points, int leaf_size) : impl_(std::make_unique<Impl>()) {
  impl_->data.points.reserve(points.size());
  impl_->original_index.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (points[i].allFinite()) {
      impl_->data.points.push_back(points[i]);
      impl_->original_index.push_back(static_cast<std::uint32_t>(i));
    }
  }
  impl_->build(leaf_size);
}

KdTree::~KdTree() = default;
KdTree::KdTree(KdTree&&) noexcept = default;
KdTree& KdTree::operator=(KdTree&&) noexcept = default;

std::size_t KdTree::size() const { return impl_->data.points.size(); }

bool KdTree::nearest(const Eigen::Vector3f& query, Neighbor& out, float max_distance_sq) const {
  if (!impl_->index) return false;
  std::uint32_t i = 0;
  float d = 0;
  nanoflann::KNNResultSet<float, std::uint32_t> result(1);
  result.init(&i, &d);
  impl_->index->findNeighbors(result, query.data(), nanoflann::SearchParams());
  if (result.size() == 0 || !(d <= max_distance_sq)) return false;
  out = {impl_->original_index[i], d};
  return true;
}

std::size_t KdTree::knn(const Eigen::Vector3f& query, std::size_t k, std::vector<Neighbor>& out) const {
  out.clear();
  if (!impl_->index || k == 0) return 0;
  // Small fixed buffers on the stack for the usual k; heap only for unusually large k.
  constexpr std::size_t kStack = 64;
  std::uint32_t stack_indices[kStack];
  float stack_distances[kStack];
  std::vector<std::uint32_t> heap_indices;
  std::vector<float> heap_distances;
  std::uint32_t* indices = stack_indices;
  float* distances = stack_distances;
  if (k > kStack) {
    heap_indices.resize(k);
    heap_distances.resize(k);
    indices = heap_indices.data();
    distances = heap_distances.data();
  }
  nanoflann::KNNResultSet<float, std::uint32_t> result(k);
  result.init(indices, distances);
  impl_->index->findNeighbors(result, query.data(), nanoflann::SearchParams());
  const std::size_t n = result.size();
  out.resize(n);
  for (std::size_t j = 0; j < n; ++j) out[j] = {impl_->original_index[indices[j]], distances[j]};
  return n;
}

std::size_t KdTree::radius(const Eigen::Vector3f& query, float radius, std::vector<Neighbor>& out,
                           bool sorted) const {
  out.clear();
  if (!impl_->index || !(radius > 0)) return 0;
  RadiusCollector collector(radius * radius, out);
  impl_->index->findNeighbors(collector, query.data(), nanoflann::SearchParams(32, 0.0f, false));
  for (Neighbor& n : out) n.index = impl_->original_index[n.index];
  if (sorted) {
    std::sort(out.begin(), out.end(), [](const Neighbor& a, const Neighbor& b) {
      return a.distance_sq < b.distance_sq || (a.distance_sq == b.distance_sq && a.index < b.index);
    });
  }
  return out.size();
}

}  // namespace recal
