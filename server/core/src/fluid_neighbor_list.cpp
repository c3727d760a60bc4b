#include "fluid_neighbor_list.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#if defined(__AVX512F__)
#include <immintrin.h>
#endif

#include "sph/kernel_cubic_monaghan1992.h"

namespace sph::detail {

namespace {
// Hood indices of the entries within h of (xi, yi, zi), self excluded, in hood order, into
// pick (room for m + 16); returns their count. m is a multiple of Neighborhood::kPad.
size_t pick_within(const float* x, const float* y, const float* z, const uint32_t* slot, size_t m,
                   float xi, float yi, float zi, float h2, uint32_t self, uint32_t* pick) {
  size_t c = 0;
#if defined(__AVX512F__)
  // 16 candidates at a time, compressed in a register (a compressing store to memory is
  // microcoded on Zen 4) and stored whole: the next store overwrites the unused tail.
  static_assert(Neighborhood::kPad % 16 == 0);
  const __m512 vx = _mm512_set1_ps(xi), vy = _mm512_set1_ps(yi), vz = _mm512_set1_ps(zi);
  const __m512 vh2 = _mm512_set1_ps(h2);
  const __m512i vself = _mm512_set1_epi32(static_cast<int>(self));
  const __m512i iota = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  for (size_t j = 0; j < m; j += 16) {
    const __m512 dx = _mm512_sub_ps(vx, _mm512_load_ps(x + j));
    const __m512 dy = _mm512_sub_ps(vy, _mm512_load_ps(y + j));
    const __m512 dz = _mm512_sub_ps(vz, _mm512_load_ps(z + j));
    const __m512 r2 = _mm512_fmadd_ps(dz, dz, _mm512_fmadd_ps(dy, dy, _mm512_mul_ps(dx, dx)));
    const __mmask16 near = _mm512_cmp_ps_mask(r2, vh2, _CMP_LT_OQ) &
                           _mm512_cmpneq_epi32_mask(_mm512_loadu_si512(slot + j), vself);
    const __m512i idx = _mm512_add_epi32(_mm512_set1_epi32(static_cast<int>(j)), iota);
    _mm512_storeu_si512(pick + c, _mm512_maskz_compress_epi32(near, idx));
    c += static_cast<size_t>(__builtin_popcount(near));
  }
#else
  for (size_t j = 0; j < m; ++j) {
    const float dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
    const float r2 = dx * dx + dy * dy + dz * dz;
    pick[c] = static_cast<uint32_t>(j);
    c += (r2 < h2) & (slot[j] != self) ? 1 : 0;
  }
#endif
  return c;
}

// Per-lane sums of a particle's blocks (FluidSums).
struct Lanes {
  float w[NeighborBlock::kLanes] = {}, gx[NeighborBlock::kLanes] = {},
        gy[NeighborBlock::kLanes] = {}, gz[NeighborBlock::kLanes] = {},
        g2[NeighborBlock::kLanes] = {};
};

// One block of the list from the hood entries pick[0..8) (lanes l < real are neighbours, the
// rest padding that points at i itself). Out of line and with every constant a value: inlined
// into the parallel region, the kernel's constants are loads through the shared data and
// GCC 12 left the loop scalar ("data ref analysis failed").
[[gnu::noinline]] void fill_block(NeighborBlock& b, const uint32_t* __restrict pick, size_t real,
                                  const float* __restrict x, const float* __restrict y,
                                  const float* __restrict z, const uint32_t* __restrict slot,
                                  float xi, float yi, float zi, const CubicKernel k, float vol0,
                                  Lanes& acc) {
#pragma omp simd
  for (int l = 0; l < NeighborBlock::kLanes; ++l) {
    const uint32_t j = pick[l];
    const float dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
    const float r = std::sqrt(dx * dx + dy * dy + dz * dz);
    const float g = vol0 * k.grad_factor(r);
    const float gx = g * dx, gy = g * dy, gz = g * dz;
    b.j[l] = slot[j];
    b.gx[l] = gx;
    b.gy[l] = gy;
    b.gz[l] = gz;
    const bool near = static_cast<size_t>(l) < real;
    acc.w[l] += near ? k.w(r) : 0.0f;
    acc.gx[l] += gx;
    acc.gy[l] += gy;
    acc.gz[l] += gz;
    acc.g2[l] += gx * gx + gy * gy + gz * gz;
  }
}

// Hood index of slot self, from the cell's neighbour rows (every slot is in its own cell's
// hood).
uint32_t hood_index(const NeighborGrid::Range* rows, int row_count, uint32_t self) {
  uint32_t at = 0;
  for (int r = 0; r < row_count; ++r) {
    if (self >= rows[r].begin && self < rows[r].end) return at + (self - rows[r].begin);
    at += rows[r].end - rows[r].begin;
  }
  return at;
}
}  // namespace

void FluidNeighborList::build(const SolverContext& ctx, const ParticleState& s, float vol0,
                              std::vector<Neighborhood>& hoods, const FluidSums* sums) {
  const NeighborGrid& grid = ctx.grid;
  const CubicKernel k(ctx.params.smoothing_length());
  const float h2 = k.h2;
  const size_t n = s.size();
  const long count = static_cast<long>(n);
  first_.resize(n);
  count_.resize(n);
  begin_.resize(n);
  thread_blocks_.resize(static_cast<size_t>(ctx.threads));
  scratch_.resize(static_cast<size_t>(ctx.threads));
  for (Neighborhood& hood : hoods) hood.invalidate();
#pragma omp parallel num_threads(ctx.threads)
  {
    const size_t t = static_cast<size_t>(omp_get_thread_num());
    Neighborhood& hood = hoods[t];
    Buffer& out = thread_blocks_[t];
    Scratch& sc = scratch_[t];
    size_t used = 0;
    long lo = count, hi = -1;
    NeighborGrid::Range rows[NeighborGrid::kMaxRows];
    int row_count = 0;
    // First build: room for 4 blocks per slot of a thread's share (~27 neighbours at spacing
    // h/2), instead of growing a quarter at a time from nothing.
    if (out.empty()) out.resize(4 * static_cast<size_t>(count / ctx.threads + 1));
#pragma omp for schedule(static) nowait
    for (long i = 0; i < count; ++i) {
      lo = std::min(lo, i);
      hi = i;
      const uint32_t cell = grid.cell_of_slot(static_cast<size_t>(i));
      if (cell != hood.cell()) {
        hood.gather(grid, cell, {s.x.data(), s.y.data(), s.z.data()});
        // The slot of each hood entry: the cell's neighbour rows in gather() order.
        row_count = grid.neighbor_rows(cell, rows);
        if (sc.slot.size() < hood.padded()) sc.slot.resize(hood.padded());
        if (sc.pick.size() < hood.padded() + 16) sc.pick.resize(hood.padded() + 16);
        size_t at = 0;
        for (int r = 0; r < row_count; ++r) {
          for (uint32_t f = rows[r].begin; f < rows[r].end; ++f) sc.slot[at++] = f;
        }
        std::fill(sc.slot.begin() + static_cast<long>(at),
                  sc.slot.begin() + static_cast<long>(hood.padded()), UINT32_MAX);
      }
      const float* x = hood.field(0);
      const float* y = hood.field(1);
      const float* z = hood.field(2);
      const size_t m = hood.padded();
      const float xi = s.x[i], yi = s.y[i], zi = s.z[i];
      const uint32_t self = static_cast<uint32_t>(i);
      uint32_t* pick = sc.pick.data();
      const uint32_t* slot = sc.slot.data();
      const size_t c = pick_within(x, y, z, slot, m, xi, yi, zi, h2, self, pick);
      // Padding lanes point at i itself (x_ii = 0, so grad W_ii comes out as exact zeros).
      const size_t nb = (c + NeighborBlock::kLanes - 1) / NeighborBlock::kLanes;
      const uint32_t own = hood_index(rows, row_count, self);
      for (size_t e = c; e < nb * NeighborBlock::kLanes; ++e) pick[e] = own;
      // Grows by a quarter when a share needs more blocks than any step before.
      if (used + nb > out.size()) {
        // (resize alone would double the capacity)
        out.reserve(std::max(used + nb, out.size() + out.size() / 4 + 64));
        out.resize(out.capacity());
      }
      NeighborBlock* blk = out.data() + used;
      constexpr int kLanes = NeighborBlock::kLanes;
      Lanes acc;
      for (size_t u = 0; u < nb; ++u) {
        fill_block(blk[u], pick + u * kLanes, c - u * kLanes, x, y, z, slot, xi, yi, zi, k, vol0,
                   acc);
      }
      if (sums != nullptr) {
        sums->w[i] = lane_sum(acc.w) + k.w(0.0f);
        sums->gx[i] = lane_sum(acc.gx);
        sums->gy[i] = lane_sum(acc.gy);
        sums->gz[i] = lane_sum(acc.gz);
        sums->g2[i] = lane_sum(acc.g2);
        sums->count[i] = static_cast<float>(c);
      }
      first_[i] = static_cast<uint32_t>(used);
      count_[i] = static_cast<uint32_t>(nb);
      used += nb;
    }
    // A static schedule hands each thread one contiguous range [lo, hi]; its buffer moves no
    // more, so the addresses can be taken now.
    for (long i = lo; i <= hi; ++i) begin_[i] = out.data() + first_[i];
  }
  for (Neighborhood& hood : hoods) hood.invalidate();
}

size_t FluidNeighborList::memory_bytes() const {
  size_t b = (first_.capacity() + count_.capacity()) * sizeof(uint32_t) +
             begin_.capacity() * sizeof(const NeighborBlock*);
  for (const Buffer& v : thread_blocks_) b += v.capacity() * sizeof(NeighborBlock);
  for (const Scratch& v : scratch_) b += (v.slot.capacity() + v.pick.capacity()) * sizeof(uint32_t);
  return b;
}

}  // namespace sph::detail
