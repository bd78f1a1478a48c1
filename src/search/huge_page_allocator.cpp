// The allocator of large search arrays, backed by transparent huge pages.
#include "armplan/search/detail/huge_page_allocator.hpp"

#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace armplan::detail {

namespace {
constexpr std::size_t kSmallPage = 4096;
std::size_t roundUp(std::size_t x, std::size_t to) {
  return (x + to - 1) / to * to;
}
}  // namespace

bool hugePagesSupported() noexcept {
#if defined(__linux__)
  return true;
#else
  return false;
#endif
}

#if defined(__linux__)
void* allocateHugePages(std::size_t bytes) {
  const std::size_t len = roundUp(bytes, kSmallPage);
  // Over-map by one huge page, then unmap the misaligned head and the tail.
  void* raw =
      mmap(nullptr, len + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) throw std::bad_alloc();
  const auto start = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t aligned = roundUp(start, kHugePage);
  const std::uintptr_t end = start + len + kHugePage;
  if (aligned > start) munmap(raw, aligned - start);
  if (end > aligned + len) munmap(reinterpret_cast<void*>(aligned + len), end - (aligned + len));
  // Best effort: whole huge pages only, so the tail stays on small pages and no memory is added.
  (void)madvise(reinterpret_cast<void*>(aligned), len / kHugePage * kHugePage, MADV_HUGEPAGE);
  return reinterpret_cast<void*>(aligned);
}

void freeHugePages(void* p, std::size_t bytes) noexcept {
  if (p != nullptr) munmap(p, roundUp(bytes, kSmallPage));
}
#else
void* allocateHugePages(std::size_t) {
  throw std::bad_alloc();
}
void freeHugePages(void*, std::size_t) noexcept {}
#endif

}  // namespace armplan::detail
