#pragma once
/// \file
/// A static bounding-volume hierarchy over a fixed set of axis-aligned boxes: which boxes
/// overlap a query box, in O(log n + hits) instead of a scan of all of them.

#include <cstdint>
#include <span>
#include <vector>

#include "armplan/collision/aabb.hpp"
#include "armplan/config.hpp"

namespace armplan {

/// Immutable box tree (median split on the longest axis of the box centres, up to 8 boxes a
/// leaf). Empty input boxes are never reported. Thread-safe for concurrent queries.
class ARMPLAN_API BoxTree {
 public:
  BoxTree() = default;
  /// Builds the tree over `boxes`; item ids are their indices.
  explicit BoxTree(std::span<const Aabb> boxes);

  /// Appends to `out` the id of every box that overlaps `query` (closed intervals), in
  /// increasing id order within each leaf; `out` is not cleared.
  void query(const Aabb& query, std::vector<std::int32_t>& out) const;

  [[nodiscard]] size_t size() const { return items_.size(); }

 private:
  struct Node {
    Aabb box;
    std::int32_t first = 0;  ///< leaf: first item; inner: left child (right child is first + 1)
    std::int32_t count = 0;  ///< leaf: number of items; inner: 0
  };
  std::int32_t build(std::span<const Aabb> boxes, std::int32_t self, std::int32_t begin,
                     std::int32_t end);
  std::vector<Node> nodes_;
  std::vector<std::int32_t> items_;  ///< box ids in leaf order
  std::vector<Aabb> boxes_;          ///< copies of the boxes, in leaf order
};

}  // namespace armplan
