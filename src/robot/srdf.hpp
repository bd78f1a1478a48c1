#pragma once
// Internal: the <disable_collisions> pairs of an SRDF (MoveIt's semantic robot description).
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace armplan::detail {

/// link_of's answer for a link off the modelled chain.
inline constexpr int kOffChain = -2;

/// Largest SRDF file read [bytes].
inline constexpr unsigned long long kMaxSrdfBytes = 16ull << 20;

/// The <disable_collisions link1="a" link2="b"/> pairs of the SRDF file at `path` as model link
/// pairs (0-based, i < j, ascending, unique). `link_of(name)` gives a URDF link's model link:
/// kBaseLink for the base (and links fixed to it), kOffChain for links off the modelled chain
/// (such pairs are dropped, as are pairs within one model link and adjacent ones, which are
/// never checked), nullopt for a name the URDF does not have. Throws armplan::Error naming the
/// file, the line and the reason (unreadable, not XML, not <robot>, an attribute missing, a link
/// the URDF does not have).
std::vector<std::pair<int, int>> srdfDisabledCollisions(
    const std::string& path, const std::function<std::optional<int>(const std::string&)>& link_of);

}  // namespace armplan::detail
