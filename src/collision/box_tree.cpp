// A static bounding-box tree over roadmap items for world-change queries.
#include "armplan/collision/box_tree.hpp"

#include <algorithm>
#include <numeric>

namespace armplan {
namespace {
constexpr std::int32_t kLeafSize = 8;
}

BoxTree::BoxTree(std::span<const Aabb> boxes) {
  for (size_t i = 0; i < boxes.size(); ++i)
    if (!boxes[i].empty()) items_.push_back(static_cast<std::int32_t>(i));
  if (items_.empty()) return;
  nodes_.reserve(2 * items_.size() / kLeafSize + 2);
  nodes_.emplace_back();
  build(boxes, 0, 0, static_cast<std::int32_t>(items_.size()));
  boxes_.reserve(items_.size());
  for (const std::int32_t id : items_) boxes_.push_back(boxes[static_cast<size_t>(id)]);
}

std::int32_t BoxTree::build(std::span<const Aabb> boxes, std::int32_t self, std::int32_t begin,
                            std::int32_t end) {
  Aabb box, centres;
  for (std::int32_t k = begin; k < end; ++k) {
    const Aabb& b = boxes[static_cast<size_t>(items_[static_cast<size_t>(k)])];
    box.extend(b);
    centres.extend(Eigen::Vector3d(0.5 * (b.lower + b.upper)));
  }
  nodes_[static_cast<size_t>(self)].box = box;
  if (end - begin <= kLeafSize) {
    std::sort(items_.begin() + begin, items_.begin() + end);
    nodes_[static_cast<size_t>(self)].first = begin;
    nodes_[static_cast<size_t>(self)].count = end - begin;
    return self;
  }
  Eigen::Index axis = 0;
  (centres.upper - centres.lower).maxCoeff(&axis);
  const std::int32_t mid = begin + (end - begin) / 2;
  std::nth_element(items_.begin() + begin, items_.begin() + mid, items_.begin() + end,
                   [&](std::int32_t a, std::int32_t b) {
                     const Aabb& A = boxes[static_cast<size_t>(a)];
                     const Aabb& B = boxes[static_cast<size_t>(b)];
                     const double ca = A.lower[axis] + A.upper[axis];
                     const double cb = B.lower[axis] + B.upper[axis];
                     return ca < cb || (ca == cb && a < b);
                   });
  const auto left = static_cast<std::int32_t>(nodes_.size());
  nodes_.emplace_back();
  nodes_.emplace_back();
  nodes_[static_cast<size_t>(self)].first = left;
  nodes_[static_cast<size_t>(self)].count = 0;
  build(boxes, left, begin, mid);
  build(boxes, left + 1, mid, end);
  return self;
}

void BoxTree::query(const Aabb& q, std::vector<std::int32_t>& out) const {
  if (nodes_.empty() || q.empty()) return;
  std::int32_t stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[static_cast<size_t>(stack[--top])];
    if (!n.box.overlaps(q)) continue;
    if (n.count > 0) {
      for (std::int32_t k = n.first; k < n.first + n.count; ++k)
        if (boxes_[static_cast<size_t>(k)].overlaps(q))
          out.push_back(items_[static_cast<size_t>(k)]);
    } else {
      stack[top++] = n.first + 1;
      stack[top++] = n.first;
    }
  }
}

}  // namespace armplan
