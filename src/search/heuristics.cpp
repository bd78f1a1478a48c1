// Search heuristics: zero and the consistent energy bound.
#include "armplan/search/heuristics.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "armplan/error.hpp"

namespace armplan {

Heuristic::Heuristic(const Eigen::MatrixXd& x, const std::vector<double>& p, double w_length,
                     double w_potential)
    // Column-major storage keeps each node's coordinates contiguous; copied to huge pages like
    // the graph, since searches read them in graph order.
    : data_(std::make_shared<const Data>(Data{LargeVector<double>(x.data(), x.data() + x.size()),
                                              LargeVector<double>(p.begin(), p.end())})),
      closed_(true),
      x_(data_->x.data()),
      p_(data_->p.empty() ? nullptr : data_->p.data()),
      dim_(x.rows()),
      w_length_(w_length),
      w_potential_(w_potential) {}

Heuristic zeroHeuristic() {
  return {};
}

Heuristic euclideanHeuristic(const Eigen::MatrixXd& points, double weight) {
  if (!(weight >= 0.0) || !std::isfinite(weight))
    throw Error("euclideanHeuristic: weight must be finite and >= 0");
  if (!points.allFinite()) throw Error("euclideanHeuristic: node coordinates must be finite");
  return Heuristic(points, {}, weight, 0.0);
}

Heuristic energyBoundHeuristic(const std::vector<double>& potential, const Eigen::MatrixXd& configs,
                               double w_energy, double w_length, double kappa) {
  if (!(w_energy >= 0.0) || !(w_length >= 0.0) || !(kappa >= 0.0) || !std::isfinite(w_energy) ||
      !std::isfinite(w_length) || !std::isfinite(kappa))
    throw Error("energyBoundHeuristic: weights and kappa must be finite and >= 0");
  if (!configs.allFinite()) throw Error("energyBoundHeuristic: configurations must be finite");
  for (const double pe : potential)
    if (!std::isfinite(pe)) throw Error("energyBoundHeuristic: potentials must be finite");
  if (static_cast<Eigen::Index>(potential.size()) != configs.cols())
    throw Error("energyBoundHeuristic: expected " + std::to_string(configs.cols()) +
                " potentials, got " + std::to_string(potential.size()));
  return Heuristic(configs, potential, w_length, w_energy * kappa);
}

}  // namespace armplan
