// The roadmap's kd-tree neighbours against brute force on seeded random point sets, with
// duplicate points and ties in distance (coordinates on a coarse lattice).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "../src/roadmap/nearest_neighbors.hpp"

using armplan::detail::KdTree;

TEST(KdTree, NeighboursEqualBruteForce) {
  std::mt19937_64 rng(17);
  std::vector<std::pair<double, int>> found, truth;
  std::vector<int> within, within_truth;
  for (int trial = 0; trial < 60; ++trial) {
    const int dof = 1 + trial % 7, n = trial % 5 == 0 ? 1 + trial / 5 : 50 + 37 * trial;
    const bool lattice = trial % 3 == 0;  // many equal distances and duplicate points
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    std::uniform_int_distribution<int> cell(-3, 3);
    Eigen::MatrixXd pts(dof, n);
    for (int c = 0; c < n; ++c)
      for (int d = 0; d < dof; ++d) pts(d, c) = lattice ? 0.5 * cell(rng) : u(rng);
    const KdTree tree(pts);
    for (int query = 0; query < 40; ++query) {
      Eigen::VectorXd q(dof);
      if (query % 2 == 0) {
        q = pts.col(query % n);
      } else {
        for (int d = 0; d < dof; ++d) q[d] = lattice ? 0.25 * cell(rng) : u(rng);
      }
      truth.clear();
      for (int c = 0; c < n; ++c) truth.emplace_back((pts.col(c) - q).squaredNorm(), c);
      std::sort(truth.begin(), truth.end());
      const int k = 1 + query % 13;
      tree.nearestK(q, k, found);
      ASSERT_EQ(found.size(), static_cast<size_t>(std::min(k, n))) << "trial " << trial;
      // The same points in the same order, the smaller index first among equal distances
      // (lattice distances are exact in double precision).
      for (size_t i = 0; i < found.size(); ++i) {
        EXPECT_NEAR(found[i].first, truth[i].first, 1e-12) << "trial " << trial << " i " << i;
        EXPECT_EQ(found[i].second, truth[i].second) << "trial " << trial << " i " << i;
      }
      const double radius = 0.3 * (query % 7) + (lattice ? 0.5 : 0.1);
      tree.withinRadius(q, radius, within);
      within_truth.clear();
      for (int c = 0; c < n; ++c)
        if ((pts.col(c) - q).norm() <= radius) within_truth.push_back(c);
      EXPECT_EQ(within, within_truth) << "trial " << trial << " radius " << radius;
    }
  }
}
