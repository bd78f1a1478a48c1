#include "armplan/search/heuristics.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "armplan/error.hpp"

namespace armplan {

Heuristic zeroHeuristic() { return {}; }

Heuristic euclideanHeuristic(Eigen::MatrixXd points, double weight) {
  if (!(weight >= 0.0)) throw Error("euclideanHeuristic: weight must be >= 0");
  // Column-major storage keeps each node's coordinates contiguous; a plain loop beats Eigen's
  // dynamic-size expression machinery for these 2..7-element vectors.
  auto p = std::make_shared<const Eigen::MatrixXd>(std::move(points));
  const Eigen::Index dim = p->rows();
  return [p, weight, dim](NodeId a, NodeId b) {
    const double* x = p->data() + dim * a;
    const double* y = p->data() + dim * b;
    double s = 0.0;
    for (Eigen::Index i = 0; i < dim; ++i) s += (y[i] - x[i]) * (y[i] - x[i]);
    return weight * std::sqrt(s);
  };
}

Heuristic energyBoundHeuristic(std::vector<double> potential, Eigen::MatrixXd configs,
                               double w_energy, double w_length, double kappa) {
  if (!(w_energy >= 0.0) || !(w_length >= 0.0) || !(kappa >= 0.0))
    throw Error("energyBoundHeuristic: weights and kappa must be >= 0");
  if (static_cast<Eigen::Index>(potential.size()) != configs.cols())
    throw Error("energyBoundHeuristic: expected " + std::to_string(configs.cols()) +
                " potentials, got " + std::to_string(potential.size()));
  auto pe = std::make_shared<const std::vector<double>>(std::move(potential));
  auto q = std::make_shared<const Eigen::MatrixXd>(std::move(configs));
  const double we = w_energy * kappa;
  return [pe, q, we, w_length](NodeId a, NodeId b) {
    const double rise = (*pe)[static_cast<size_t>(b)] - (*pe)[static_cast<size_t>(a)];
    return we * std::max(0.0, rise) + w_length * (q->col(b) - q->col(a)).norm();
  };
}

}  // namespace armplan
