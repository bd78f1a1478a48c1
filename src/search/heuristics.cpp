#include "armplan/search/heuristics.hpp"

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
  if (!(weight >= 0.0)) throw Error("euclideanHeuristic: weight must be >= 0");
  return Heuristic(points, {}, weight, 0.0);
}

Heuristic energyBoundHeuristic(const std::vector<double>& potential, const Eigen::MatrixXd& configs,
                               double w_energy, double w_length, double kappa) {
  if (!(w_energy >= 0.0) || !(w_length >= 0.0) || !(kappa >= 0.0))
    throw Error("energyBoundHeuristic: weights and kappa must be >= 0");
  if (static_cast<Eigen::Index>(potential.size()) != configs.cols())
    throw Error("energyBoundHeuristic: expected " + std::to_string(configs.cols()) +
                " potentials, got " + std::to_string(potential.size()));
  return Heuristic(configs, potential, w_length, w_energy * kappa);
}

}  // namespace armplan
