#pragma once
// Private: a TBB parallel_for over [0, count) in an arena of `threads` threads (0: all cores).
// Bodies write to their own indices only, so results do not depend on the thread count.

#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstddef>

namespace armplan::detail {

/// The arena size for a request of `threads` (0: all cores): at most the cores TBB may use,
/// since it cannot run more workers than that (and warns on stderr when asked to).
inline int arenaThreads(int threads) {
  const int cores = tbb::info::default_concurrency();
  return threads <= 0 ? cores : std::min(threads, cores);
}

template <class Body>
void parallelFor(size_t count, int threads, Body&& body, size_t grain = 16) {
  if (count == 0) return;
  tbb::task_arena arena(arenaThreads(threads));
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, count, grain),
                      [&](const tbb::blocked_range<size_t>& r) { body(r); });
  });
}

}  // namespace armplan::detail
