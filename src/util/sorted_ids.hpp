#pragma once
// Internal: sorted lists of distinct node or edge ids.
#include <algorithm>
#include <cstdint>
#include <iterator>
#include <vector>

namespace armplan::detail {

/// Sorts v and removes repeated ids.
inline void sortUnique(std::vector<std::int32_t>& v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
}

/// into ← into ∪ from, both sorted lists of distinct ids (the result is one too).
inline void mergeSorted(std::vector<std::int32_t>& into, std::vector<std::int32_t>&& from) {
  if (from.empty()) return;
  if (into.empty()) {
    into = std::move(from);
    return;
  }
  std::vector<std::int32_t> both;
  both.reserve(into.size() + from.size());
  std::set_union(into.begin(), into.end(), from.begin(), from.end(), std::back_inserter(both));
  into = std::move(both);
}

}  // namespace armplan::detail
