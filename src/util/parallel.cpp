// Parallel loops in one shared oneTBB arena per thread count.
#include "parallel.hpp"

#include <memory>
#include <mutex>
#include <vector>

namespace armplan::detail {

tbb::task_arena& sharedArena(int threads) {
  const int n = arenaThreads(threads);
  static std::mutex mutex;
  // Never destroyed: arenas outlive every caller, including static destructors that may run
  // parallel work at exit, and TBB's own shutdown.
  static auto* arenas = new std::vector<std::unique_ptr<tbb::task_arena>>();
  const std::lock_guard<std::mutex> lock(mutex);
  if (arenas->size() <= static_cast<size_t>(n)) arenas->resize(static_cast<size_t>(n) + 1);
  auto& a = (*arenas)[static_cast<size_t>(n)];
  if (!a) {
    a = std::make_unique<tbb::task_arena>(n);
    a->initialize();
  }
  return *a;
}

}  // namespace armplan::detail
