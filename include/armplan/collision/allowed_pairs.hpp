#pragma once
/// \file
/// Allowed-collision pairs the way MoveIt's setup assistant finds them: links that touch in
/// (almost) every configuration, which self-collision checks must skip to be usable at all.

#include <cstdint>
#include <utility>
#include <vector>

#include "armplan/config.hpp"
#include "armplan/robot/model.hpp"

namespace armplan {

/// How allowedCollisionPairs samples.
struct ARMPLAN_API AllowedPairsOptions {
  double padding = 0.05;   ///< link padding of the checks [m] (the roadmap's, or more)
  int samples = 2000;      ///< random configurations within the joint limits
  std::uint64_t seed = 1;  ///< of the samples
  double always = 0.99;    ///< a pair touching in at least this share of them is allowed
  bool never = false;      ///< also allow pairs that touch in none (MoveIt's "never")
};

/// Non-adjacent link pairs (0-based, i < j, ascending; kBaseLink = −1 for the base shapes, when
/// the robot has them) that touch with the padding in at least
/// `always` of the samples, and with `never` those that touch in none. The model's own
/// allowed_collisions are not consulted (every non-adjacent pair is tested).
[[nodiscard]] ARMPLAN_API std::vector<std::pair<int, int>> allowedCollisionPairs(
    const RobotModel& model, const AllowedPairsOptions& options = {});

/// Share of `options.samples` random configurations (the same samples) in self-collision with
/// the padding, skipping adjacent links and the model's allowed pairs: how usable
/// self-collision checking is for the arm (0 = never in contact, 1 = always).
[[nodiscard]] ARMPLAN_API double selfCollisionShare(const RobotModel& model,
                                                    const AllowedPairsOptions& options = {});

}  // namespace armplan
