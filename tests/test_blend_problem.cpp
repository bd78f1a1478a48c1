// The trajectory stage's optimiser: its analytic gradients equal differences of the full
// objective and constraints, on the whole problem and on windows of it.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>

#include "../src/trajectory/blend_problem.hpp"
#include "armplan/actuation/dc_motor.hpp"
#include "random_robot.hpp"

using namespace armplan;

TEST(BlendProblem, GradientsEqualDifferencesOfTheFullProblem) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto random = [&](int n) {
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v[i] = u(rng);
    return v;
  };
  for (int trial = 0; trial < 12; ++trial) {
    const int n = trial % 2 ? 6 : 3, m = 4 + trial % 6;
    // Prismatic joints on some; geared motors (voltage and current limits) and effort limits
    // on others, so that every electrical term is active somewhere.
    RobotSpec spec = test::randomChain(rng, n, trial % 4 == 3);
    const bool geared = trial % 4 >= 2;
    for (auto& j : spec.joints) {
      j.limits.lower = -3.0, j.limits.upper = 3.0;
      j.limits.velocity = 1.0 + 0.5 * u(rng);
      j.limits.acceleration = 3.0 + u(rng);
      if (trial % 3 == 1) j.limits.effort = 5.0 + 4.0 * u(rng);
    }
    const RobotModel arm(spec);
    SimulationParams sp;
    sp.dt = 2e-4;  // stable for the light links the random arms may have (the optimiser uses none)
    sp.regeneration = trial % 3 != 0;
    if (geared) sp.electrical = ElectricalModel::QuasiStatic;
    const EdgeSimulator sim(
        arm,
        std::vector<MotorParams>(static_cast<size_t>(n),
                                 motorPreset(geared ? MotorPreset::Geared : MotorPreset::Thesis)),
        ControllerParams{}, sp);
    Eigen::MatrixXd w(n, m);
    w.col(0).setZero();
    for (int k = 1; k < m; ++k) w.col(k) = w.col(k - 1) + 0.4 * random(n);
    const bool moving = trial % 6 >= 4;
    const Eigen::VectorXd v0 = moving ? Eigen::VectorXd(0.3 * random(n)) : Eigen::VectorXd::Zero(n);
    const Eigen::VectorXd a0 = moving ? Eigen::VectorXd(0.5 * random(n)) : Eigen::VectorXd::Zero(n);
    TrajectoryOptions o;
    o.time_weight = trial % 2 ? 5.0 : 0.0;
    detail::BlendProblem p(sim, o, w, 1e3, v0, a0);
    std::vector<double> x, lo, hi;
    p.start(x, lo, hi);
    // Somewhere inside the bounds, not at the start (its own stream: the arms drawn above do
    // not depend on how many variables there are).
    std::mt19937_64 rng_x(static_cast<std::uint64_t>(trial));
    for (size_t i = 0; i < x.size(); ++i)
      x[i] = std::clamp(x[i] + 0.2 * u(rng_x), lo[i] + 1e-3, hi[i] - 1e-3);
    // The whole problem, or a window of it inside the route.
    const int S = m - 1;
    if (trial % 3 == 2)
      p.select(x, 1, S - 2);
    else
      p.select(x, 0, S - 1);
    x = p.freeValues(x);
    const int N = p.variables(), M = p.constraintCount();
    std::vector<double> grad(static_cast<size_t>(N)), jac(static_cast<size_t>(N * M));
    std::vector<double> c(static_cast<size_t>(M)), cp(c.size()), cm(c.size());
    const double f = p.objective(x.data(), grad.data());
    p.constraints(c.data(), x.data(), jac.data());
    for (int i = 0; i < N; ++i) {
      std::vector<double> xp = x, xm = x;
      const double d = 1e-6;
      xp[static_cast<size_t>(i)] += d;
      xm[static_cast<size_t>(i)] -= d;
      const double fp = p.objective(xp.data(), nullptr);
      p.constraints(cp.data(), xp.data(), nullptr);
      const double fm = p.objective(xm.data(), nullptr);
      // The objective is smooth: central differences of the full problem.
      EXPECT_NEAR(grad[static_cast<size_t>(i)], (fp - fm) / (2 * d),
                  1e-5 * std::max(1.0, std::abs(f)))
          << "trial " << trial << " variable " << i;
      // The constraints are maxima over samples: the same forward step on the full problem.
      for (int r = 0; r < M; ++r)
        EXPECT_NEAR(jac[static_cast<size_t>(r * N + i)],
                    (cp[static_cast<size_t>(r)] - c[static_cast<size_t>(r)]) / d, 1e-3)
            << "trial " << trial << " constraint " << r << " variable " << i;
    }
  }
}
