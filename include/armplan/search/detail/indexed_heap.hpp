#pragma once
/// \file
/// Internal (detail/): not a stable API; plan through armplan/search/planner.hpp (makePlanner,
/// Planner).
/// Indexed d-ary min-heap keyed by node id: every operation O(log n), no lazy duplicates.
/// Thread safety: one thread at a time per heap.

#include <algorithm>
#include <cstdint>
#include <functional>
#include <type_traits>
#include <vector>

#include "armplan/config.hpp"
#include "armplan/search/detail/huge_page_allocator.hpp"

namespace armplan {

/// Min-heap of (key, id) with a position index per id, so that a given id can have its key
/// decreased or increased, or be removed, in O(log_D n). Ids are dense in [0, capacity).
/// `Less` orders keys: either less(key_a, key_b) (lexicographic keys are plain structs with
/// operator<), or less(key_a, id_a, key_b, id_b) for an order whose rare key ties are broken by
/// something looked up from the ids (D* Lite reads its secondary key from node state).
template <typename Key, int D = 4, typename Less = std::less<Key>>
class IndexedHeap {
  static_assert(D >= 2, "arity must be at least 2");

 public:
  /// At least 8-byte aligned, so a packed key of a double plus an int32 (D* Lite's 12-byte key)
  /// makes a 16-byte entry with the double aligned.
  struct alignas(alignof(Key) > 8 ? alignof(Key) : 8) Entry {
    Key key;
    std::int32_t id;
  };

  explicit IndexedHeap(int capacity = 0, Less less = Less()) : less_(less) { resize(capacity); }

  /// Makes room for ids [0, capacity); empties the heap.
  void resize(int capacity) {
    pos_.assign(static_cast<size_t>(capacity), kAbsent);
    heap_.clear();
  }
  [[nodiscard]] bool empty() const { return heap_.empty(); }
  [[nodiscard]] int size() const { return static_cast<int>(heap_.size()); }
  [[nodiscard]] bool contains(std::int32_t id) const {
    return pos_[static_cast<size_t>(id)] != kAbsent;
  }
  [[nodiscard]] const Entry& top() const {
    ARMPLAN_ASSERT(!empty());
    return heap_.front();
  }
  /// The entry that becomes the top if the top is popped (the smallest child of the root);
  /// requires size() >= 2. Searches prefetch its data one expansion ahead.
  [[nodiscard]] const Entry& runnerUp() const {
    ARMPLAN_ASSERT(size() >= 2);
    return heap_[static_cast<size_t>(minChild(heap_.data(), 1, size()))];
  }
  [[nodiscard]] const Key& key(std::int32_t id) const {
    return heap_[static_cast<size_t>(pos_[static_cast<size_t>(id)])].key;
  }

  /// Inserts id (must not be present).
  void push(std::int32_t id, const Key& key) {
    ARMPLAN_ASSERT(!contains(id));
    // Past 64 entries grow by 1.5x, not the usual 2x: the open list is a large share of a
    // planner's memory (up to 44% of the nodes in a D* Lite repair), and doubling alone can
    // add 16 bytes/node.
    if (const size_t cap = heap_.capacity(); heap_.size() == cap)
      heap_.reserve(cap < 64 ? std::max<size_t>(16, 2 * cap) : cap + cap / 2);
    heap_.push_back(Entry{key, id});
    siftUp(static_cast<std::int32_t>(heap_.size()) - 1);
  }
  /// Changes the key of a present id, in either direction. The direction is found by comparing
  /// with the parent, not with the old key, so an id-aware order whose tie-break data for this id
  /// changed together with the key is handled too.
  void update(std::int32_t id, const Key& key) {
    const std::int32_t i = pos_[static_cast<size_t>(id)];
    ARMPLAN_ASSERT(i != kAbsent);
    heap_[static_cast<size_t>(i)].key = key;
    if (i > 0 && before(heap_[static_cast<size_t>(i)], heap_[static_cast<size_t>((i - 1) / D)]))
      siftUp(i);
    else
      siftDown(i);
  }
  /// Inserts or updates; returns true if the id was inserted.
  bool pushOrUpdate(std::int32_t id, const Key& key) {
    if (contains(id)) {
      update(id, key);
      return false;
    }
    push(id, key);
    return true;
  }
  /// Removes the top entry.
  void pop() { removeAt(0); }
  /// Removes a present id.
  void remove(std::int32_t id) { removeAt(pos_[static_cast<size_t>(id)]); }
  /// Empties the heap in O(size).
  void clear() {
    for (const Entry& e : heap_) pos_[static_cast<size_t>(e.id)] = kAbsent;
    heap_.clear();
  }
  void reserve(int n) { heap_.reserve(static_cast<size_t>(n)); }
  /// Heap memory held [bytes].
  [[nodiscard]] size_t memoryBytes() const {
    return heap_.capacity() * sizeof(Entry) + pos_.capacity() * sizeof(std::int32_t);
  }
  /// Checks the heap property and the index (for tests).
  [[nodiscard]] bool valid() const {
    for (size_t i = 0; i < heap_.size(); ++i) {
      if (pos_[static_cast<size_t>(heap_[i].id)] != static_cast<std::int32_t>(i)) return false;
      if (i > 0 && before(heap_[i], heap_[(i - 1) / D])) return false;
    }
    return true;
  }

 private:
  static constexpr std::int32_t kAbsent = -1;

  [[nodiscard]] bool before(const Key& ka, std::int32_t ia, const Key& kb, std::int32_t ib) const {
    if constexpr (std::is_invocable_r_v<bool, const Less&, const Key&, std::int32_t, const Key&,
                                        std::int32_t>)
      return less_(ka, ia, kb, ib);
    else
      return less_(ka, kb);
  }
  [[nodiscard]] bool before(const Entry& a, const Entry& b) const {
    return before(a.key, a.id, b.key, b.id);
  }
  void place(std::int32_t i, const Entry& e) {
    heap_[static_cast<size_t>(i)] = e;
    pos_[static_cast<size_t>(e.id)] = i;
  }
  /// Index of the smallest of the children [first, min(first + D, n)). The selection is
  /// branch-free: these comparisons are unpredictable, and a mispredict per level used to
  /// dominate pops on large searches. Full groups (the common case) unroll at compile time.
  [[nodiscard]] std::int32_t minChild(const Entry* h, std::int32_t first, std::int32_t n) const {
    // (c if key(c) < key(b) else b), without a branch.
    auto pick = [&](std::int32_t b, std::int32_t c) {
      const std::int32_t mask = -static_cast<std::int32_t>(before(h[c], h[b]));
      return (c & mask) | (b & ~mask);
    };
    if constexpr (D == 4) {
      if (first + 4 <= n) {  // a balanced tournament: two independent pairs, then the winners
        const std::int32_t a = pick(first, first + 1);
        const std::int32_t b = pick(first + 2, first + 3);
        return pick(a, b);
      }
    }
    std::int32_t best = first;
    if (first + D <= n) {
      for (std::int32_t c = first + 1; c < first + D; ++c) best = pick(best, c);
    } else {
      for (std::int32_t c = first + 1; c < n; ++c) best = pick(best, c);
    }
    return best;
  }
  void siftUp(std::int32_t i) {
    Entry* h = heap_.data();
    const Entry e = h[i];
    while (i > 0) {
      const std::int32_t parent = (i - 1) / D;
      if (!before(e, h[parent])) break;
      place(i, h[parent]);
      i = parent;
    }
    place(i, e);
  }
  void siftDown(std::int32_t i) {
    Entry* h = heap_.data();
    const Entry e = h[i];
    const auto n = static_cast<std::int32_t>(heap_.size());
    for (;;) {
      const std::int32_t first = D * i + 1;
      if (first >= n) break;
      const std::int32_t best = minChild(h, first, n);
      if (!before(h[best], e)) break;
      place(i, h[best]);
      i = best;
    }
    place(i, e);
  }
  void removeAt(std::int32_t i) {
    ARMPLAN_ASSERT(i >= 0 && i < size());
    pos_[static_cast<size_t>(heap_[static_cast<size_t>(i)].id)] = kAbsent;
    const Entry last = heap_.back();
    heap_.pop_back();
    const auto n = static_cast<std::int32_t>(heap_.size());
    if (i == n) return;
    if (i > 0 && before(last, heap_[static_cast<size_t>((i - 1) / D)])) {
      place(i, last);
      siftUp(i);
      return;
    }
    // Bottom-up (Floyd): walk the hole down to a leaf along smallest children without
    // comparing against `last`, then sift `last` up from there. The moved-in last element
    // almost always belongs near the bottom, so this saves one comparison per level.
    Entry* h = heap_.data();
    for (;;) {
      const std::int32_t first = D * i + 1;
      if (first >= n) break;
      const std::int32_t best = minChild(h, first, n);
      place(i, h[best]);
      i = best;
    }
    place(i, last);
    siftUp(i);
  }

  Less less_;
  std::vector<Entry> heap_;
  LargeVector<std::int32_t> pos_;  ///< position per id (or kAbsent)
};

}  // namespace armplan
