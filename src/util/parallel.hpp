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

/// The process's arena of arenaThreads(threads) threads, created on first use and kept until
/// the process exits. Arenas are made once because oneTBB's arena creation and destruction
/// gets slower and holds more memory with every arena a process has made; world updates run
/// parallel loops at a controller's rate. Safe to call from any thread.
tbb::task_arena& sharedArena(int threads);

template <class Body>
void parallelFor(size_t count, int threads, Body&& body, size_t grain = 16) {
  if (count == 0) return;
  if (count <= grain || arenaThreads(threads) == 1) {  // one chunk: no worker to wake
    body(tbb::blocked_range<size_t>(0, count, grain));
    return;
  }
  sharedArena(threads).execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, count, grain),
                      [&](const tbb::blocked_range<size_t>& r) { body(r); });
  });
}

}  // namespace armplan::detail
