#pragma once
// Internal: exact nearest neighbours of roadmap configurations in joint space (Euclidean), by a
// static kd-tree with a bounding box per node. Built once over the columns of a matrix; queries
// are const and share no mutable state, so many threads query one tree. Ties in distance are
// broken by the smaller column index: every answer is a function of the points alone.

#include <Eigen/Core>
#include <utility>
#include <vector>

namespace armplan::detail {

class KdTree {
 public:
  /// Over the columns of `points` (dof × N), which must outlive the tree.
  explicit KdTree(const Eigen::MatrixXd& points);

  /// The `k` columns nearest to `q` (fewer if there are fewer), nearest first, as
  /// (squared distance, column); `out` is reused.
  void nearestK(const Eigen::Ref<const Eigen::VectorXd>& q, int k,
                std::vector<std::pair<double, int>>& out) const;
  /// Every column within distance `radius` of `q` (‖p − q‖ <= radius), in column order.
  void withinRadius(const Eigen::Ref<const Eigen::VectorXd>& q, double radius,
                    std::vector<int>& out) const;

 private:
  struct Node {
    int first = 0, count = 0;   // its points: ids_[first, first + count)
    int left = -1, right = -1;  // children (-1: a leaf)
    int dim = 0;                // split dimension
    double split = 0.0;         // left: coordinate < split or the median's (coordinate, id) below
  };
  int build(int first, int count);
  [[nodiscard]] double boxDistance2(int node, const double* q) const;
  [[nodiscard]] double distance2(int id, const double* q) const;

  const Eigen::MatrixXd& points_;
  int dof_ = 0;
  std::vector<int> ids_;
  std::vector<Node> nodes_;
  std::vector<double> boxes_;  // per node: dof lower bounds, then dof upper bounds
};

}  // namespace armplan::detail
