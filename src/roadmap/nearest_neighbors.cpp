// Exact joint-space nearest neighbours by a static kd-tree (nearest_neighbors.hpp).
#include "nearest_neighbors.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace armplan::detail {
namespace {

constexpr int kLeaf = 12;  // points per leaf at most

}  // namespace

KdTree::KdTree(const Eigen::MatrixXd& points)
    : points_(points), dof_(static_cast<int>(points.rows())) {
  const int n = static_cast<int>(points.cols());
  ids_.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) ids_[static_cast<size_t>(i)] = i;
  nodes_.reserve(static_cast<size_t>(2 * (n / kLeaf + 1)));
  if (n > 0) build(0, n);
}

int KdTree::build(int first, int count) {
  const int at = static_cast<int>(nodes_.size());
  nodes_.push_back({first, count, -1, -1, 0, 0.0});
  // The node's box.
  const size_t box = boxes_.size();
  boxes_.resize(box + 2 * static_cast<size_t>(dof_));
  double* lo = &boxes_[box];
  double* hi = lo + dof_;
  std::fill(lo, lo + dof_, std::numeric_limits<double>::infinity());
  std::fill(hi, hi + dof_, -std::numeric_limits<double>::infinity());
  for (int k = first; k < first + count; ++k) {
    const double* p = points_.col(ids_[static_cast<size_t>(k)]).data();
    for (int d = 0; d < dof_; ++d) {
      lo[d] = std::min(lo[d], p[d]);
      hi[d] = std::max(hi[d], p[d]);
    }
  }
  if (count <= kLeaf) return at;
  int dim = 0;
  for (int d = 1; d < dof_; ++d)
    if (hi[d] - lo[d] > hi[dim] - lo[dim]) dim = d;
  // The median by (coordinate, id): the halves are a function of the points alone.
  const int half = count / 2;
  auto below = [&](int a, int b) {
    const double ca = points_(dim, a), cb = points_(dim, b);
    return ca < cb || (ca == cb && a < b);
  };
  auto begin = ids_.begin() + first;
  std::nth_element(begin, begin + half, begin + count, below);
  nodes_[static_cast<size_t>(at)].dim = dim;
  nodes_[static_cast<size_t>(at)].split = points_(dim, ids_[static_cast<size_t>(first + half)]);
  const int left = build(first, half);
  const int right = build(first + half, count - half);
  nodes_[static_cast<size_t>(at)].left = left;
  nodes_[static_cast<size_t>(at)].right = right;
  return at;
}

double KdTree::distance2(int id, const double* q) const {
  const double* p = points_.col(id).data();
  double s = 0.0;
  for (int d = 0; d < dof_; ++d) s += (p[d] - q[d]) * (p[d] - q[d]);
  return s;
}

double KdTree::boxDistance2(int node, const double* q) const {
  const double* lo = &boxes_[static_cast<size_t>(node) * 2 * static_cast<size_t>(dof_)];
  const double* hi = lo + dof_;
  double s = 0.0;
  for (int d = 0; d < dof_; ++d) {
    const double e = std::max({lo[d] - q[d], q[d] - hi[d], 0.0});
    s += e * e;
  }
  return s;
}

void KdTree::nearestK(const Eigen::Ref<const Eigen::VectorXd>& qv, int k,
                      std::vector<std::pair<double, int>>& out) const {
  out.clear();
  if (nodes_.empty() || k <= 0) return;
  const double* q = qv.data();  // a Ref's coefficients are contiguous
  // `out` is a max-heap by (squared distance, id) of the k best so far.
  auto visit = [&](auto&& self, int node) -> void {
    const Node& nd = nodes_[static_cast<size_t>(node)];
    if (static_cast<int>(out.size()) == k && boxDistance2(node, q) > out.front().first) return;
    if (nd.left < 0) {
      for (int i = nd.first; i < nd.first + nd.count; ++i) {
        const int id = ids_[static_cast<size_t>(i)];
        const std::pair<double, int> c{distance2(id, q), id};
        if (static_cast<int>(out.size()) < k) {
          out.push_back(c);
          std::push_heap(out.begin(), out.end());
        } else if (c < out.front()) {
          std::pop_heap(out.begin(), out.end());
          out.back() = c;
          std::push_heap(out.begin(), out.end());
        }
      }
      return;
    }
    const bool left_first = q[nd.dim] < nd.split;
    self(self, left_first ? nd.left : nd.right);
    self(self, left_first ? nd.right : nd.left);
  };
  visit(visit, 0);
  std::sort_heap(out.begin(), out.end());
}

void KdTree::withinRadius(const Eigen::Ref<const Eigen::VectorXd>& qv, double radius,
                          std::vector<int>& out) const {
  out.clear();
  if (nodes_.empty() || !(radius >= 0.0)) return;
  const double* q = qv.data();
  const double r2 = radius * radius * (1.0 + 1e-12);  // the box test: never prunes a point in
  auto visit = [&](auto&& self, int node) -> void {
    const Node& nd = nodes_[static_cast<size_t>(node)];
    if (boxDistance2(node, q) > r2) return;
    if (nd.left < 0) {
      for (int i = nd.first; i < nd.first + nd.count; ++i) {
        const int id = ids_[static_cast<size_t>(i)];
        if (std::sqrt(distance2(id, q)) <= radius) out.push_back(id);
      }
      return;
    }
    self(self, nd.left);
    self(self, nd.right);
  };
  visit(visit, 0);
  std::sort(out.begin(), out.end());
}

}  // namespace armplan::detail
