#pragma once
// Graph generators for the planner benchmarks (bench/ and `arm_plan bench`): k-NN graphs of
// random points (PRM-like) and an 8-connected grid with random cell costs, and the blocked
// patches of the replanning benchmarks.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "armplan/search/graph.hpp"

namespace armplan::bench {

struct TestGraph {
  DirectedGraph graph;
  std::vector<double> cost;
  Eigen::MatrixXd points;  // node coordinates (columns)
  NodeId start = 0, goal = 0;
  int width = 0;  // grid only
};

/// k nearest neighbours (symmetrized: both directions, each with its own cost) of n uniform
/// points in [0,1]^dim; cost = length · (1 + 0.3·u) per direction, so costs are asymmetric and
/// the Euclidean heuristic is consistent. Start/goal: points nearest two opposite corners.
inline TestGraph knnGraph(int n, int dim, int k, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  TestGraph t;
  t.points.resize(dim, n);
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < dim; ++d) t.points(d, i) = u(rng);
  // Uniform grid of cells, stored as one sorted index (cell-major), sized so that the k nearest
  // neighbours usually lie within the 3^dim cells around a point; rings of cells grow until the
  // k-th candidate is closer than the ring's guaranteed radius, so the result is exact.
  const double unit_ball = std::pow(M_PI, dim / 2.0) / std::tgamma(dim / 2.0 + 1.0);
  const double r_k = std::pow(static_cast<double>(k) / (unit_ball * n), 1.0 / dim);
  const int cells = std::clamp(static_cast<int>(std::floor(1.0 / (1.1 * r_k))), 1,
                               std::max(1, static_cast<int>(std::pow(n / 2.0, 1.0 / dim))));
  auto cellOf = [&](int i, int d) {
    return std::min(cells - 1, static_cast<int>(t.points(d, i) * cells));
  };
  long long total_cells = 1;
  for (int d = 0; d < dim; ++d) total_cells *= cells;
  std::vector<long long> cell_of(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    long long key = 0;
    for (int d = 0; d < dim; ++d) key = key * cells + cellOf(i, d);
    cell_of[static_cast<size_t>(i)] = key;
  }
  std::vector<int> order(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) order[static_cast<size_t>(i)] = i;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return cell_of[static_cast<size_t>(a)] < cell_of[static_cast<size_t>(b)];
  });
  std::vector<int> cell_start(static_cast<size_t>(total_cells) + 1, 0);
  for (int i = 0; i < n; ++i)
    ++cell_start[static_cast<size_t>(cell_of[static_cast<size_t>(i)]) + 1];
  for (size_t c = 1; c < cell_start.size(); ++c) cell_start[c] += cell_start[c - 1];
  std::vector<std::pair<NodeId, NodeId>> und;
  // The k best (squared distance, index) pairs so far as a max-heap: a candidate is computed
  // only until its partial distance exceeds the k-th, and ties go to the smaller index, so the
  // result equals a full sort's.
  std::vector<std::pair<double, int>> best;
  std::vector<int> lo(static_cast<size_t>(dim)), cur(static_cast<size_t>(dim));
  const double* pts = t.points.data();
  for (int i = 0; i < n; ++i) {
    const double* pi = pts + static_cast<size_t>(i) * static_cast<size_t>(dim);
    for (int ring = 1;; ++ring) {
      best.clear();
      for (int d = 0; d < dim; ++d) lo[static_cast<size_t>(d)] = cellOf(i, d) - ring;
      cur = lo;
      for (;;) {
        bool inside = true;
        long long key = 0;
        for (int d = 0; d < dim; ++d) {
          const int v = cur[static_cast<size_t>(d)];
          if (v < 0 || v >= cells) inside = false;
          key = key * cells + v;
        }
        if (inside)
          for (int q = cell_start[static_cast<size_t>(key)];
               q < cell_start[static_cast<size_t>(key) + 1]; ++q) {
            const int j = order[static_cast<size_t>(q)];
            if (j == i) continue;
            const bool full = static_cast<int>(best.size()) == k;
            const double bound =
                full ? best.front().first : std::numeric_limits<double>::infinity();
            const double* pj = pts + static_cast<size_t>(j) * static_cast<size_t>(dim);
            double dd = 0.0;
            for (int d = 0; d < dim && dd <= bound; ++d) dd += (pj[d] - pi[d]) * (pj[d] - pi[d]);
            if (dd > bound) continue;
            const std::pair<double, int> c{dd, j};
            if (!full) {
              best.push_back(c);
              std::push_heap(best.begin(), best.end());
            } else if (c < best.front()) {
              std::pop_heap(best.begin(), best.end());
              best.back() = c;
              std::push_heap(best.begin(), best.end());
            }
          }
        int d = 0;
        while (d < dim && ++cur[static_cast<size_t>(d)] > lo[static_cast<size_t>(d)] + 2 * ring) {
          cur[static_cast<size_t>(d)] = lo[static_cast<size_t>(d)];
          ++d;
        }
        if (d == dim) break;
      }
      const double safe = static_cast<double>(ring) / cells;
      if (static_cast<int>(best.size()) >= k) {
        if (best.front().first <= safe * safe || ring >= cells) break;
      } else if (ring >= cells) {
        break;
      }
    }
    std::sort(best.begin(), best.end());
    for (const auto& [dist, j] : best) und.push_back({std::min(i, j), std::max(i, j)});
  }
  std::sort(und.begin(), und.end());
  und.erase(std::unique(und.begin(), und.end()), und.end());
  std::vector<std::pair<NodeId, NodeId>> edges;
  for (auto [a, b] : und) {
    const double len = (t.points.col(a) - t.points.col(b)).norm();
    edges.push_back({a, b});
    t.cost.push_back(len * (1.0 + 0.3 * u(rng)));
    edges.push_back({b, a});
    t.cost.push_back(len * (1.0 + 0.3 * u(rng)));
  }
  t.graph = DirectedGraph(n, edges);
  auto nearest = [&](double corner) {
    int best = 0;
    double bd = 1e300;
    for (int i = 0; i < n; ++i) {
      const double dd = (t.points.col(i).array() - corner).matrix().squaredNorm();
      if (dd < bd) {
        bd = dd;
        best = i;
      }
    }
    return best;
  };
  t.start = nearest(0.0);
  t.goal = nearest(1.0);
  return t;
}

/// 8-connected W x W grid, cell costs uniform in [1, 10]; edge u→v costs its length times the
/// mean of the two cell costs (so the Euclidean heuristic with weight 1 is consistent).
inline TestGraph gridGraph(int W, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(1.0, 10.0);
  TestGraph t;
  t.width = W;
  const int n = W * W;
  std::vector<double> cell(static_cast<size_t>(n));
  for (double& v : cell) v = u(rng);
  t.points.resize(2, n);
  std::vector<std::pair<NodeId, NodeId>> edges;
  edges.reserve(static_cast<size_t>(n) * 8);
  t.cost.reserve(static_cast<size_t>(n) * 8);
  for (int r = 0; r < W; ++r)
    for (int c = 0; c < W; ++c) {
      const int id = r * W + c;
      t.points(0, id) = c;
      t.points(1, id) = r;
      for (int dr = -1; dr <= 1; ++dr)
        for (int dc = -1; dc <= 1; ++dc) {
          if ((dr | dc) == 0 || r + dr < 0 || r + dr >= W || c + dc < 0 || c + dc >= W) continue;
          const int j = (r + dr) * W + c + dc;
          edges.push_back({id, j});
          t.cost.push_back((dr != 0 && dc != 0 ? std::sqrt(2.0) : 1.0) * 0.5 *
                           (cell[static_cast<size_t>(id)] + cell[static_cast<size_t>(j)]));
        }
    }
  t.graph = DirectedGraph(n, edges);
  t.start = 0;
  t.goal = n - 1;
  return t;
}

/// The blocked patch: on the grid a 10x10 block of cells around `centre`; on k-NN graphs the
/// centre and its 9 nearest nodes by coordinates (about 100 edges each way).
inline std::vector<NodeId> patchAround(const TestGraph& t, NodeId centre) {
  std::vector<NodeId> patch;
  if (t.width > 0) {
    const int r0 = centre / t.width, c0 = centre % t.width;
    for (int r = r0 - 5; r < r0 + 5; ++r)
      for (int c = c0 - 5; c < c0 + 5; ++c)
        if (r >= 0 && c >= 0 && r < t.width && c < t.width) patch.push_back(r * t.width + c);
  } else {
    std::vector<std::pair<double, NodeId>> d;
    for (NodeId i = 0; i < t.graph.numNodes(); ++i)
      d.push_back({(t.points.col(i) - t.points.col(centre)).squaredNorm(), i});
    const size_t k = std::min<size_t>(d.size(), 10);
    std::partial_sort(d.begin(), d.begin() + static_cast<long>(k), d.end());
    for (size_t i = 0; i < k; ++i) patch.push_back(d[i].second);
  }
  return patch;
}

/// A replanning benchmark on `t` after a first search found `path` (start ... goal).
struct ReplanCase {
  NodeId robot = 0;           ///< the arm, 10 % along the path
  std::vector<NodeId> patch;  ///< nodes to block (never the robot or the goal)
};

/// where: 0 blocks a patch just ahead of the robot (6 nodes further along the path), 1 near the
/// goal, 2 around the node farthest from the path (sampled every 7th node).
inline ReplanCase replanCase(const TestGraph& t, const std::vector<NodeId>& path, int where) {
  ReplanCase c;
  const size_t len = path.size();
  c.robot = path[len / 10];
  NodeId centre;
  if (where == 0) {
    centre = path[std::min(len - 2, len / 10 + 6)];
  } else if (where == 1) {
    centre = path[len - 1 - std::max<size_t>(1, len / 20)];
  } else {
    NodeId best = 0;
    double bd = -1;
    for (NodeId i = 0; i < t.graph.numNodes(); i += 7) {
      double dmin = 1e300;
      for (NodeId q : path)
        dmin = std::min(dmin, (t.points.col(i) - t.points.col(q)).squaredNorm());
      if (dmin > bd) {
        bd = dmin;
        best = i;
      }
    }
    centre = best;
  }
  c.patch = patchAround(t, centre);
  std::erase_if(c.patch, [&](NodeId u) { return u == c.robot || u == t.goal; });
  return c;
}

}  // namespace armplan::bench
