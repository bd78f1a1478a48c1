#pragma once
/// \file
/// Heuristics h(a, b): a lower bound on the cost of going from node a to node b.
/// Thread safety: a Heuristic is immutable; copies share read-only data, and calls from many
/// threads are safe if the user callable is.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <concepts>
#include <functional>
#include <memory>
#include <span>
#include <type_traits>
#include <vector>

#include "armplan/config.hpp"
#include "armplan/search/detail/huge_page_allocator.hpp"
#include "armplan/search/graph.hpp"

namespace armplan {

/// Lower bound h(from, to) on the cost from `from` to `to`. Must be consistent:
/// h(a, c) <= cost(a, b) + h(b, c) for every edge a→b, and h(a, a) = 0.
///
/// Either the built-in closed form w_L·‖x_to − x_from‖₂ + w_E·max(0, p_to − p_from) over node
/// coordinates x and potentials p (made by euclideanHeuristic / energyBoundHeuristic, and
/// evaluated inline: planners call h once or more per node reached, and an indirect call
/// there costs as much as the formula), or any callable double(NodeId, NodeId). A
/// default-constructed Heuristic is h = 0.
///
/// A callable's values are clamped to max(0, h): that keeps a consistent h consistent (and a
/// NaN becomes 0, still a valid bound), and the planners rely on keys being >= +0.
class ARMPLAN_API Heuristic {
 public:
  Heuristic() = default;
  // Copy only (a move is a copy): the closed form's raw pointers stay valid in every copy, and
  // a moved-from Heuristic must not keep pointing into data it no longer owns.
  Heuristic(const Heuristic&) = default;
  Heuristic& operator=(const Heuristic&) = default;
  template <typename F>
  requires(!std::same_as<std::decay_t<F>, Heuristic> &&
           !std::is_base_of_v<Eigen::EigenBase<std::decay_t<F>>, std::decay_t<F>> &&
           std::is_invocable_r_v<double, const std::decay_t<F>&, NodeId, NodeId>) Heuristic(F f)
      : fn_(std::move(f)) {}  // NOLINT: implicit, like std::function

  [[nodiscard]] double operator()(NodeId from, NodeId to) const {
    if (closed_) [[likely]] {
      switch (dim_) {  // fixed dimensions unroll
        case 2:
          return bound<2>(from, to);
        case 3:
          return bound<3>(from, to);
        case 6:
          return bound<6>(from, to);
        case 7:
          return bound<7>(from, to);
        default:
          return bound<0>(from, to);
      }
    }
    return fn_ ? std::max(0.0, fn_(from, to)) : 0.0;  // see the class comment
  }
  /// Hints the CPU to fetch what h(·, u) and h(u, ·) read about each u in `nodes` (their
  /// coordinates and potentials). Searches call it for the nodes they are about to relax.
  ARMPLAN_ALWAYS_INLINE void prefetch(std::span<const NodeId> nodes) const {
    if (!closed_) return;
    for (const NodeId u : nodes) ARMPLAN_PREFETCH(x_ + dim_ * u, 0, 3);
    if (p_ != nullptr)
      for (const NodeId u : nodes) ARMPLAN_PREFETCH(p_ + u, 0, 3);
  }
  /// True for h = 0 (nothing set).
  [[nodiscard]] bool isZero() const { return !closed_ && !fn_; }

 private:
  friend Heuristic euclideanHeuristic(const Eigen::MatrixXd& points, double weight);
  friend Heuristic energyBoundHeuristic(const std::vector<double>& potential,
                                        const Eigen::MatrixXd& configs, double w_energy,
                                        double w_length, double kappa);
  struct Data {
    LargeVector<double> x;  ///< coordinates, node after node (dim_ each)
    LargeVector<double> p;  ///< potential per node (empty: no potential term)
  };
  Heuristic(const Eigen::MatrixXd& x, const std::vector<double>& p, double w_length,
            double w_potential);

  template <int Dim>
  [[nodiscard]] double bound(NodeId from, NodeId to) const {
    const Eigen::Index dim = Dim > 0 ? Dim : dim_;
    const double* a = x_ + dim * from;
    const double* b = x_ + dim * to;
    double s = 0.0;
    for (Eigen::Index i = 0; i < dim; ++i) s += (b[i] - a[i]) * (b[i] - a[i]);
    const double len = w_length_ * std::sqrt(s);
    if (p_ == nullptr) return len;
    return w_potential_ * std::max(0.0, p_[to] - p_[from]) + len;
  }

  std::shared_ptr<const Data> data_;  ///< owns what x_ and p_ point into (shared by copies)
  bool closed_ = false;               ///< the closed form (else fn_, else 0)
  const double* x_ = nullptr;
  const double* p_ = nullptr;
  Eigen::Index dim_ = 0;
  double w_length_ = 0.0, w_potential_ = 0.0;
  std::function<double(NodeId, NodeId)> fn_;
};

/// h = 0 (Dijkstra / uninformed D* Lite).
[[nodiscard]] ARMPLAN_API Heuristic zeroHeuristic();

/// h = weight · ‖x_to − x_from‖₂ over node coordinates (columns of `points`, e.g. joint values).
/// Consistent when every edge costs at least weight times its straight-line length.
[[nodiscard]] ARMPLAN_API Heuristic euclideanHeuristic(const Eigen::MatrixXd& points,
                                                       double weight = 1.0);

/// The energy bound: h = w_E · κ · max(0, PE(to) − PE(from)) + w_L · ‖q_to − q_from‖,
/// with `potential` the arm's potential energy per node [J] and `configs` the joint values.
[[nodiscard]] ARMPLAN_API Heuristic energyBoundHeuristic(const std::vector<double>& potential,
                                                         const Eigen::MatrixXd& configs,
                                                         double w_energy, double w_length,
                                                         double kappa = 1.0);

}  // namespace armplan
