// How the core's OpenMP loops share their iterations among a team (internal, not installed).
#pragma once

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

namespace sph::detail {

// Slot loops hand out chunks of kSlotChunk slots on demand (schedule(dynamic)) instead of one
// fixed share per thread. When another process holds a core (a viewer, a build, a browser),
// the thread that shares it runs at half speed; with fixed shares the whole team waited for
// it, and 2 threads were no faster than 1. Each slot's result is computed alone, in a fixed
// order, so which thread takes a chunk changes no bit of it. 512 slots are ~64 grid cells:
// the per-thread neighbourhood copy is reused as with fixed shares, and a chunk costs one
// atomic increment.
inline constexpr int kSlotChunk = 512;

// The chunks of n slots, and chunk c's slots [chunk_begin(c), chunk_end(c, n)).
inline long chunk_count(size_t n) {
  return static_cast<long>((n + kSlotChunk - 1) / kSlotChunk);
}
inline size_t chunk_begin(long c) {
  return static_cast<size_t>(c) * kSlotChunk;
}
inline size_t chunk_end(long c, size_t n) {
  return std::min(n, chunk_begin(c + 1));
}

// Hands out the chunks [0, count) of a loop among a team, as schedule(dynamic) does, but with
// each thread starting on a share of its own: thread t takes [t count / T, (t + 1) count / T)
// front to back, and only when that is done takes the others' chunks from their back ends.
// With free cores every thread then handles the same slots in every pass of a step, and what
// one pass writes the next reads from the same core's cache: with chunks dealt in turn, the
// neighbours of half the slots were written on the other core, and moving those cache lines
// cost the Müller step a third of its time. A thread that shares its core with another
// process still falls behind without holding the team up: the other takes its chunks.
// reset() runs outside the parallel region (or before a barrier); next() is thread-safe.
class ChunkQueue {
 public:
  void reset(long count, int threads) {
    if (threads > kInline && threads != heap_threads_) {
      heap_ = std::make_unique<Share[]>(static_cast<size_t>(threads));
      heap_threads_ = threads;
    }
    shares_ = threads > kInline ? heap_.get() : inline_;
    threads_ = threads;
    for (int t = 0; t < threads; ++t) {
      const auto front = static_cast<uint64_t>(count * t / threads);
      const auto back = static_cast<uint64_t>(count * (t + 1) / threads);
      shares_[t].range.store(front << 32 | back, std::memory_order_relaxed);
    }
  }
  // The next chunk for thread t, or -1 when every chunk has been taken.
  long next(int t) {
    for (int k = 0; k < threads_; ++k) {
      const int owner = (t + k) % threads_;
      std::atomic<uint64_t>& range = shares_[owner].range;
      uint64_t r = range.load(std::memory_order_relaxed);
      for (;;) {
        const uint64_t front = r >> 32, back = r & 0xFFFFFFFFu;
        if (front >= back) break;
        // Its own share from the front, another's from the back.
        const uint64_t taken = k == 0 ? front : back - 1;
        const uint64_t rest = k == 0 ? (front + 1) << 32 | back : front << 32 | (back - 1);
        if (range.compare_exchange_weak(r, rest, std::memory_order_relaxed)) {
          return static_cast<long>(taken);
        }
      }
    }
    return -1;
  }

 private:
  struct alignas(64) Share {
    std::atomic<uint64_t> range{0};  // front << 32 | back
  };
  // Teams of up to kInline threads need no allocation: a queue is made for every pass.
  static constexpr int kInline = 4;
  Share inline_[kInline];
  std::unique_ptr<Share[]> heap_;
  int heap_threads_ = 0;
  Share* shares_ = inline_;
  int threads_ = 0;
};

// The chunks of count for this thread of the team, from queue (inside a parallel region, every
// thread of the team; no barrier at the end).
template <class Body>
void take_chunks(ChunkQueue& queue, const Body& body) {
  const int t = omp_get_thread_num();
  for (long c; (c = queue.next(t)) >= 0;) body(c);
}

// body(begin, end) for the slots of every kSlotChunk chunk of [0, n), on a team of threads
// that takes the chunks from a ChunkQueue's shares: a loop that writes what the next pass reads
// (a sort's permutation, a solver's records), so that each thread's slots stay on its core.
template <class Body>
void for_each_slot_chunk(int threads, size_t n, const Body& body) {
  ChunkQueue queue;
  queue.reset(chunk_count(n), threads);
#pragma omp parallel num_threads(threads)
  take_chunks(queue, [&](long c) { body(chunk_begin(c), chunk_end(c, n)); });
}

}  // namespace sph::detail
