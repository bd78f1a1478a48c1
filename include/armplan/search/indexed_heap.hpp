#pragma once
/// \file
/// Indexed d-ary min-heap keyed by node id: every operation O(log n), no lazy duplicates.

#include <cassert>
#include <cstdint>
#include <functional>
#include <vector>

namespace armplan {

/// Min-heap of (key, id) with a position index per id, so that a given id can have its key
/// decreased or increased, or be removed, in O(log_D n). Ids are dense in [0, capacity).
/// `Less` orders keys (lexicographic keys are plain structs with operator<).
template <typename Key, int D = 4, typename Less = std::less<Key>>
class IndexedHeap {
  static_assert(D >= 2, "arity must be at least 2");

 public:
  struct Entry {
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
  [[nodiscard]] bool contains(std::int32_t id) const { return pos_[static_cast<size_t>(id)] != kAbsent; }
  [[nodiscard]] const Entry& top() const {
    assert(!empty());
    return heap_.front();
  }
  [[nodiscard]] const Key& key(std::int32_t id) const {
    return heap_[static_cast<size_t>(pos_[static_cast<size_t>(id)])].key;
  }

  /// Inserts id (must not be present).
  void push(std::int32_t id, const Key& key) {
    assert(!contains(id));
    heap_.push_back(Entry{key, id});
    siftUp(static_cast<std::int32_t>(heap_.size()) - 1);
  }
  /// Changes the key of a present id, in either direction.
  void update(std::int32_t id, const Key& key) {
    const std::int32_t i = pos_[static_cast<size_t>(id)];
    assert(i != kAbsent);
    const bool up = less_(key, heap_[static_cast<size_t>(i)].key);
    heap_[static_cast<size_t>(i)].key = key;
    if (up) siftUp(i); else siftDown(i);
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
      if (i > 0 && less_(heap_[i].key, heap_[(i - 1) / D].key)) return false;
    }
    return true;
  }

 private:
  static constexpr std::int32_t kAbsent = -1;

  void place(std::int32_t i, const Entry& e) {
    heap_[static_cast<size_t>(i)] = e;
    pos_[static_cast<size_t>(e.id)] = i;
  }
  void siftUp(std::int32_t i) {
    const Entry e = heap_[static_cast<size_t>(i)];
    while (i > 0) {
      const std::int32_t parent = (i - 1) / D;
      if (!less_(e.key, heap_[static_cast<size_t>(parent)].key)) break;
      place(i, heap_[static_cast<size_t>(parent)]);
      i = parent;
    }
    place(i, e);
  }
  void siftDown(std::int32_t i) {
    const Entry e = heap_[static_cast<size_t>(i)];
    const auto n = static_cast<std::int32_t>(heap_.size());
    for (;;) {
      const std::int32_t first = D * i + 1;
      if (first >= n) break;
      const std::int32_t last = first + D < n ? first + D : n;
      std::int32_t best = first;
      for (std::int32_t c = first + 1; c < last; ++c)
        if (less_(heap_[static_cast<size_t>(c)].key, heap_[static_cast<size_t>(best)].key)) best = c;
      if (!less_(heap_[static_cast<size_t>(best)].key, e.key)) break;
      place(i, heap_[static_cast<size_t>(best)]);
      i = best;
    }
    place(i, e);
  }
  void removeAt(std::int32_t i) {
    assert(i >= 0 && i < size());
    pos_[static_cast<size_t>(heap_[static_cast<size_t>(i)].id)] = kAbsent;
    const Entry last = heap_.back();
    heap_.pop_back();
    if (i == static_cast<std::int32_t>(heap_.size())) return;
    heap_[static_cast<size_t>(i)] = last;
    pos_[static_cast<size_t>(last.id)] = i;
    if (i > 0 && less_(last.key, heap_[static_cast<size_t>((i - 1) / D)].key)) siftUp(i);
    else siftDown(i);
  }

  Less less_;
  std::vector<Entry> heap_;
  std::vector<std::int32_t> pos_;
};

}  // namespace armplan
