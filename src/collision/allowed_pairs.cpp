// Allowed-collision pairs from random configurations: what touches always (and never).
#include "armplan/collision/allowed_pairs.hpp"

#include <random>
#include <string>

#include "armplan/collision/checker.hpp"
#include "armplan/error.hpp"

namespace armplan {

namespace {

/// Calls f(contacts) with the non-adjacent link pairs that touch (with the padding) at each of
/// `o.samples` seeded uniform configurations within the joint limits.
template <class F>
void forEachSample(const RobotModel& model, const AllowedPairsOptions& o, const char* who, F&& f) {
  if (!(o.samples >= 1 && o.samples <= 10000000))
    throw Error(std::string(who) + ": samples must be in [1, 10^7]");
  if (!(o.always > 0.0 && o.always <= 1.0))
    throw Error(std::string(who) + ": always must be in (0, 1]");
  const CollisionChecker checker(model, World{}, CheckerOptions{true, o.padding});
  CollisionWorkspace ws(checker);
  const int n = model.dof();
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::VectorXd lo = model.lowerLimits(), hi = model.upperLimits();
  Eigen::VectorXd q(n);
  std::vector<std::pair<int, int>> contacts;
  for (int k = 0; k < o.samples; ++k) {
    for (int j = 0; j < n; ++j) q[j] = lo[j] + (hi[j] - lo[j]) * unit(rng);
    checker.selfContacts(ws, q, contacts);
    f(contacts);
  }
}

}  // namespace

std::vector<std::pair<int, int>> allowedCollisionPairs(const RobotModel& model,
                                                       const AllowedPairsOptions& o) {
  const int n = model.dof(), m = n + 1;  // the base first (kBaseLink)
  std::vector<int> touching(static_cast<size_t>(m * m), 0);
  forEachSample(model, o, "allowedCollisionPairs", [&](const auto& contacts) {
    for (const auto& [a, b] : contacts) ++touching[static_cast<size_t>((a + 1) * m + b + 1)];
  });
  std::vector<std::pair<int, int>> out;
  const int first = model.baseShapes().empty() ? 0 : kBaseLink;
  for (int a = first; a < n; ++a)
    for (int b = a + 2; b < n; ++b) {
      const int c = touching[static_cast<size_t>((a + 1) * m + b + 1)];
      if (c >= o.always * o.samples || (o.never && c == 0)) out.emplace_back(a, b);
    }
  return out;
}

double selfCollisionShare(const RobotModel& model, const AllowedPairsOptions& o) {
  int colliding = 0;
  forEachSample(model, o, "selfCollisionShare", [&](const auto& contacts) {
    for (const auto& [a, b] : contacts)
      if (!model.collisionAllowed(a, b)) {
        ++colliding;
        return;
      }
  });
  return static_cast<double>(colliding) / o.samples;
}

}  // namespace armplan
