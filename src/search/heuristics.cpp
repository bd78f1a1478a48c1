#include "armplan/search/heuristics.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "armplan/error.hpp"

namespace armplan {

Heuristic zeroHeuristic() { return {}; }

namespace {
/// weight·‖p_b − p_a‖ over columns of `p`, with the dimension fixed at compile time (Dim > 0,
/// unrolled) or read at run time (Dim = 0).
template <int Dim>
Heuristic euclideanOfDim(std::shared_ptr<const Eigen::MatrixXd> p, double weight) {
  const Eigen::Index dim = Dim > 0 ? Dim : p->rows();
  return [p = std::move(p), weight, dim](NodeId a, NodeId b) {
    const double* x = p->data() + dim * a;
    const double* y = p->data() + dim * b;
    double s = 0.0;
    for (Eigen::Index i = 0; i < (Dim > 0 ? Dim : dim); ++i) s += (y[i] - x[i]) * (y[i] - x[i]);
    return weight * std::sqrt(s);
  };
}
}  // namespace

Heuristic euclideanHeuristic(Eigen::MatrixXd points, double weight) {
  if (!(weight >= 0.0)) throw Error("euclideanHeuristic: weight must be >= 0");
  // Column-major storage keeps each node's coordinates contiguous; a plain loop beats Eigen's
  // dynamic-size expression machinery for these 2..7-element vectors, and a compile-time
  // dimension lets it unroll (planners call h about once per node reached).
  auto p = std::make_shared<const Eigen::MatrixXd>(std::move(points));
  switch (p->rows()) {
    case 2: return euclideanOfDim<2>(std::move(p), weight);
    case 3: return euclideanOfDim<3>(std::move(p), weight);
    case 6: return euclideanOfDim<6>(std::move(p), weight);
    case 7: return euclideanOfDim<7>(std::move(p), weight);
    default: return euclideanOfDim<0>(std::move(p), weight);
  }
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
