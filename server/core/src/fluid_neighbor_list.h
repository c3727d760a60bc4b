// Per-step fluid neighbour lists for iterative solvers (internal, not installed). DFSPH's
// Jacobi iterations run two neighbour sums each, 15-30 per step; over the gathered 27-cell
// hoods every sum tests ~216 candidates and re-evaluates the kernel gradient for each, of which
// ~27 lie within h. SPlisHSPlasH builds each particle's list once a step; this keeps the
// neighbours within h (self excluded) with V0 grad W_ij, so an iteration reads ~32 entries.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "sph/neighborhood.h"
#include "sph/particles.h"
#include "sph/solver.h"

namespace sph::detail {

// Eight neighbours of one particle: slots and V0 grad W_ij. A particle's last block is padded
// with its own slot and a zero gradient, which adds exact zeros to every sum (v_i - v_i = 0,
// (k_i + k_i) 0 = 0), so the solver loops run whole blocks of 8 lanes. 128 bytes.
struct alignas(64) NeighborBlock {
  static constexpr int kLanes = 8;
  uint32_t j[kLanes];
  float gx[kLanes], gy[kLanes], gz[kLanes];
};
static_assert(sizeof(NeighborBlock) == 128);

// The lanes of a block sum added in a fixed order (the same for any thread count).
inline float lane_sum(const float (&a)[NeighborBlock::kLanes]) {
  return ((a[0] + a[4]) + (a[2] + a[6])) + ((a[1] + a[5]) + (a[3] + a[7]));
}

// Sums over each particle's list that the build gets for free, by slot: sum_j W_ij (self
// included), sum_j V0 grad W_ij, sum_j |V0 grad W_ij|^2, and the neighbour count (self
// excluded), for DFSPH's factor (2017 eq. 11) without a pass of its own.
struct FluidSums {
  float* w;
  float *gx, *gy, *gz;
  float* g2;
  float* count;
};

class FluidNeighborList {
 public:
  // Lists of every fluid slot, from the current positions and grid (valid until they change).
  // Each particle's entries are in the order its hood holds them (the cell's neighbour rows),
  // so the lists, and every sum over them, do not depend on the thread count. Each thread fills
  // its own buffer for a contiguous share of the slots (schedule static). hoods: one per
  // thread, left invalidated. sums, when given, receives the FluidSums.
  void build(const SolverContext& ctx, const ParticleState& s, float vol0,
             std::vector<Neighborhood>& hoods, const FluidSums* sums = nullptr);

  const NeighborBlock* blocks(size_t i) const { return begin_[i]; }
  uint32_t block_count(size_t i) const { return count_[i]; }
  size_t memory_bytes() const;

 private:
  using Buffer = std::vector<NeighborBlock, CacheLineAllocator<NeighborBlock>>;
  std::vector<Buffer> thread_blocks_;
  std::vector<uint32_t> first_;  // block offset of slot i in its thread's buffer
  std::vector<uint32_t> count_;  // blocks of slot i
  std::vector<const NeighborBlock*> begin_;
  // Per thread: the slot of each hood entry, and the entries within h of one particle.
  struct Scratch {
    std::vector<uint32_t> slot, pick;
  };
  std::vector<Scratch> scratch_;
};

}  // namespace sph::detail
