#pragma once
// Worlds the benchmarks share.
#include <cmath>
#include <random>
#include <string>

#include "armplan/collision/world.hpp"

namespace armplan::bench {

/// 20 boxes on a ring around the PUMA 560's base (clear of the base column), 0.1–0.3 m sides.
inline World pumaCell() {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  World w;
  for (int i = 0; i < 20; ++i) {
    const double a = 2.0 * M_PI * u(rng), r = 0.55 + 0.35 * u(rng);
    Obstacle o;
    o.name = "box" + std::to_string(i);
    o.shape.kind = Shape::Kind::Box;
    o.shape.pose = Eigen::Translation3d(r * std::cos(a), r * std::sin(a), 0.2 + 0.9 * u(rng)) *
                   Eigen::Isometry3d::Identity();
    o.shape.size = Eigen::Vector3d(0.1 + 0.2 * u(rng), 0.1 + 0.2 * u(rng), 0.1 + 0.2 * u(rng));
    w.obstacles.push_back(o);
  }
  return w;
}

}  // namespace armplan::bench
