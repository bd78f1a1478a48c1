#pragma once
/// \file
/// Internal (detail/): not a stable API; plan through armplan/search/planner.hpp (makePlanner,
/// Planner).
/// Allocator for the large arrays of graphs and searches, backed by transparent huge pages.
/// Thread safety: the allocator is stateless; each container is as thread-safe as std::vector.

#include <cstddef>
#include <new>
#include <vector>

#include "armplan/config.hpp"

namespace armplan {

namespace detail {
/// Fresh anonymous memory of `bytes` (>= kHugePage), 2 MiB-aligned, with every whole 2 MiB
/// of it advised for transparent huge pages; throws std::bad_alloc. Linux only.
[[nodiscard]] ARMPLAN_API void* allocateHugePages(std::size_t bytes);
ARMPLAN_API void freeHugePages(void* p, std::size_t bytes) noexcept;
/// True where allocateHugePages is available (Linux).
[[nodiscard]] ARMPLAN_API bool hugePagesSupported() noexcept;
inline constexpr std::size_t kHugePage = std::size_t{2} << 20;
}  // namespace detail

/// std::allocator for arrays a search streams through in graph order, not address order (CSR
/// arcs, arc costs, per-node state): with 4 KiB pages a 10^6-node graph spans far more pages
/// than the TLB holds, and nearly every node visit pays a page walk. Allocations of at least
/// 2 MiB come from fresh memory aligned to and advised for 2 MiB pages (best effort: the
/// kernel may decline, e.g. with THP disabled); smaller ones, and other platforms, use
/// operator new. Only whole 2 MiB stretches are advised, so no memory is added beyond 4 KiB
/// rounding.
template <typename T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() = default;
  template <typename U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}  // NOLINT: rebinding

  [[nodiscard]] T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    if (large(bytes)) return static_cast<T*>(detail::allocateHugePages(bytes));
    return static_cast<T*>(::operator new(bytes));
  }
  void deallocate(T* p, std::size_t n) noexcept {
    const std::size_t bytes = n * sizeof(T);
    if (large(bytes))
      detail::freeHugePages(p, bytes);
    else
      ::operator delete(p);
  }
  template <typename U>
  bool operator==(const HugePageAllocator<U>&) const noexcept {
    return true;
  }

 private:
  static bool large(std::size_t bytes) noexcept {
    return bytes >= detail::kHugePage && detail::hugePagesSupported();
  }
};

/// A std::vector on huge pages (see HugePageAllocator).
template <typename T>
using LargeVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace armplan
