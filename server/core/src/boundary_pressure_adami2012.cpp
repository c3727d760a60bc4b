#include "boundary_pressure_adami2012.h"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "loop_schedule.h"
#include "sph/boundary_akinci2012.h"
#include "sph/kernel_cubic_monaghan1992.h"

namespace sph::detail {

namespace {
// Joins per-thread pair lists in thread order; start[k + 1] holds item k's pair count on entry
// and its end offset on return.
template <class P>
void join(const std::vector<std::vector<P>>& per_thread, std::vector<uint32_t>& start,
          std::vector<P>& pairs) {
  start[0] = 0;
  for (size_t k = 1; k < start.size(); ++k) start[k] += start[k - 1];
  pairs.clear();
  for (const auto& v : per_thread) pairs.insert(pairs.end(), v.begin(), v.end());
}
}  // namespace

void WallPressure::prepare(const SolverContext& ctx, const ParticleState& s, PassScratch* scratch) {
  const BoundaryModel& bm = *ctx.boundary;
  const NeighborGrid& bgrid = bm.grid();
  const NeighborGrid& grid = ctx.grid;
  // The boundary particles a fluid particle can reach are those in the 27 boundary cells
  // around the fluid's: mark the boundary cells that hold fluid, then their neighbourhoods.
  // (Asking the fluid grid about every boundary particle cost a fifth of a WCSPH step in a
  // thin slab, where most of them are far from any fluid.)
  fluid_cells_.assign(bgrid.cell_count(), 0);
  const long fluid = static_cast<long>(s.size());
#pragma omp parallel for num_threads(ctx.threads) schedule(dynamic, ::sph::detail::kSlotChunk)
  for (long i = 0; i < fluid; ++i) {
    std::atomic_ref<uint8_t>(fluid_cells_[bgrid.cell_of(s.x[i], s.y[i], s.z[i])])
        .store(1, std::memory_order_relaxed);
  }
  reach_.assign(bm.size(), 0);
  for (size_t c = 0; c < fluid_cells_.size(); ++c) {
    if (fluid_cells_[c] == 0) continue;
    NeighborGrid::Range rows[NeighborGrid::kMaxRows];
    const int row_count = bgrid.neighbor_rows(static_cast<uint32_t>(c), rows);
    for (int r = 0; r < row_count; ++r) {
      std::fill(reach_.begin() + rows[r].begin, reach_.begin() + rows[r].end, uint8_t{1});
    }
  }
  const long count = static_cast<long>(bm.size());
  cell_.resize(bm.size());
#pragma omp parallel for num_threads(ctx.threads) schedule(dynamic, ::sph::detail::kSlotChunk)
  for (long b = 0; b < count; ++b) {
    cell_[b] = reach_[b] != 0 ? grid.cell_of(bm.x()[b], bm.y()[b], bm.z()[b]) : UINT32_MAX;
  }
  // Counting sort by cell (stable: within a cell, boundary slot order).
  start_.assign(grid.cell_count() + 1, 0u);
  for (long b = 0; b < count; ++b) {
    if (cell_[b] != UINT32_MAX) ++start_[cell_[b] + 1];
  }
  for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
  active_.resize(start_.back());
  for (long b = 0; b < count; ++b) {
    if (cell_[b] != UINT32_MAX) active_[start_[cell_[b]]++] = static_cast<uint32_t>(b);
  }
  if (scratch != nullptr) {
    keep_weights(ctx, s, scratch->fluid);
    keep_gradients(ctx, s, scratch->boundary);
  }
}

// Each thread collects the pairs of its contiguous share of active_ (a static schedule), and
// the shares are joined in thread order: the same lists for any thread count. Each particle's
// count goes to pair_start_ first; the offsets are made absolute after the join. The weights are
// computed over a gathered hood (vectorised); the slot of hood entry j is the j-th slot of
// the cell's neighbour rows, the order gather() copies them in.
void WallPressure::keep_weights(const SolverContext& ctx, const ParticleState& s,
                                std::vector<Neighborhood>& hoods) {
  const BoundaryModel& bm = *ctx.boundary;
  const CubicKernel k(ctx.params.smoothing_length());
  const float gx = static_cast<float>(ctx.params.gravity.x);
  const float gy = static_cast<float>(ctx.params.gravity.y);
  const float gz = static_cast<float>(ctx.params.gravity.z);
  const long count = static_cast<long>(active_.size());
  head_.resize(active_.size());
  pair_start_.resize(active_.size() + 1);
  thread_pairs_.resize(static_cast<size_t>(ctx.threads));
  thread_w_.resize(static_cast<size_t>(ctx.threads));
  // Cleared here, not by their threads: a smaller team than asked for must not leave stale
  // pairs behind.
  for (auto& v : thread_pairs_) v.clear();
  for (Neighborhood& hood : hoods) hood.invalidate();
#pragma omp parallel num_threads(ctx.threads)
  {
    const size_t t = static_cast<size_t>(omp_get_thread_num());
    Neighborhood& hood = hoods[t];
    std::vector<Pair>& out = thread_pairs_[t];
    std::vector<float>& wj = thread_w_[t];
    NeighborGrid::Range rows[NeighborGrid::kMaxRows];
    int row_count = 0;
#pragma omp for schedule(static)
    for (long a = 0; a < count; ++a) {
      const uint32_t b = active_[a];
      const uint32_t cell = cell_[b];
      if (cell != hood.cell()) {
        hood.gather(ctx.grid, cell, {s.x.data(), s.y.data(), s.z.data(), s.density.data()});
        row_count = ctx.grid.neighbor_rows(cell, rows);
      }
      const float bx = bm.x()[b], by = bm.y()[b], bz = bm.z()[b];
      const float* x = hood.field(0);
      const float* y = hood.field(1);
      const float* z = hood.field(2);
      const float* rho = hood.field(3);
      const size_t m = hood.padded();
      if (wj.size() < m) wj.resize(m);
      float* w = wj.data();
      float sw = 0.0f, sh = 0.0f;
#pragma omp simd reduction(+ : sw, sh)
      for (size_t j = 0; j < m; ++j) {
        const float dx = bx - x[j], dy = by - y[j], dz = bz - z[j];
        const float wv = k.w(std::sqrt(dx * dx + dy * dy + dz * dz));
        w[j] = wv;
        sw += wv;
        sh += rho[j] * (gx * dx + gy * dy + gz * dz) * wv;
      }
      const float inv = sw > 0.0f ? 1.0f / sw : 0.0f;
      const size_t first = out.size();
      size_t j = 0;
      for (int r = 0; r < row_count; ++r) {
        for (uint32_t f = rows[r].begin; f < rows[r].end; ++f, ++j) {
          if (w[j] > 0.0f) out.push_back({f, w[j] * inv});
        }
      }
      head_[a] = sh * inv;
      pair_start_[a + 1] = static_cast<uint32_t>(out.size() - first);
    }
  }
  for (Neighborhood& hood : hoods) hood.invalidate();
  join(thread_pairs_, pair_start_, pairs_);
}

// As keep_weights, from the fluid's side: each thread keeps the pairs of its contiguous share
// of the fluid slots.
void WallPressure::keep_gradients(const SolverContext& ctx, const ParticleState& s,
                                  std::vector<Neighborhood>& hoods) {
  const BoundaryModel& bm = *ctx.boundary;
  const NeighborGrid& bgrid = bm.grid();
  const CubicKernel k(ctx.params.smoothing_length());
  const float h2 = k.h2;
  const long count = static_cast<long>(s.size());
  grad_start_.resize(s.size() + 1);
  thread_grads_.resize(static_cast<size_t>(ctx.threads));
  for (auto& v : thread_grads_) v.clear();
  for (Neighborhood& hood : hoods) hood.invalidate();
#pragma omp parallel num_threads(ctx.threads)
  {
    const size_t t = static_cast<size_t>(omp_get_thread_num());
    Neighborhood& hood = hoods[t];
    std::vector<GradPair>& out = thread_grads_[t];
    NeighborGrid::Range rows[NeighborGrid::kMaxRows];
    int row_count = 0;
#pragma omp for schedule(static)
    for (long i = 0; i < count; ++i) {
      const uint32_t cell = bgrid.cell_of(s.x[i], s.y[i], s.z[i]);
      if (cell != hood.cell()) {
        hood.gather(bgrid, cell, {bm.x(), bm.y(), bm.z()});
        row_count = bgrid.neighbor_rows(cell, rows);
      }
      const uint32_t first = static_cast<uint32_t>(out.size());
      if (hood.size() > 0) {
        const float xi = s.x[i], yi = s.y[i], zi = s.z[i];
        const float* bx = hood.field(0);
        const float* by = hood.field(1);
        const float* bz = hood.field(2);
        size_t j = 0;
        for (int r = 0; r < row_count; ++r) {
          for (uint32_t b = rows[r].begin; b < rows[r].end; ++b, ++j) {
            const float dx = xi - bx[j], dy = yi - by[j], dz = zi - bz[j];
            const float r2 = dx * dx + dy * dy + dz * dz;
            if (!(r2 < h2)) continue;
            const float g = k.grad_factor(std::sqrt(r2));
            out.push_back({b, g * dx, g * dy, g * dz});
          }
        }
      }
      grad_start_[i + 1] = static_cast<uint32_t>(out.size()) - first;
    }
  }
  for (Neighborhood& hood : hoods) hood.invalidate();
  join(thread_grads_, grad_start_, grads_);
}

void WallPressure::update_with_weights(const SolverContext& ctx, const float* v, float hydro,
                                       std::vector<float>& applied,
                                       std::vector<float>& change) const {
  const BoundaryModel& bm = *ctx.boundary;
  const long count = static_cast<long>(active_.size());
#pragma omp parallel for num_threads(ctx.threads) schedule(dynamic, ::sph::detail::kSlotChunk)
  for (long a = 0; a < count; ++a) {
    const uint32_t b = active_[a];
    float sum = 0.0f;
    for (uint32_t e = pair_start_[a]; e < pair_start_[a + 1]; ++e)
      sum += pairs_[e].w * v[pairs_[e].slot];
    const float value = sum + hydro * head_[a];
    const float q =
        pair_start_[a + 1] > pair_start_[a] ? std::max(0.0f, value) * bm.volume()[b] : 0.0f;
    change[b] = q - applied[b];
    applied[b] = q;
  }
}

void WallPressure::extrapolate(const SolverContext& ctx, const ParticleState& s, const float* v,
                               float hydro, float scale, std::vector<Neighborhood>& hoods,
                               std::vector<float>& q) const {
  const BoundaryModel& bm = *ctx.boundary;
  q.assign(bm.size(), 0.0f);
  const CubicKernel k(ctx.params.smoothing_length());
  const float gx = hydro * static_cast<float>(ctx.params.gravity.x);
  const float gy = hydro * static_cast<float>(ctx.params.gravity.y);
  const float gz = hydro * static_cast<float>(ctx.params.gravity.z);
  for (Neighborhood& hood : hoods) hood.invalidate();
  const long count = static_cast<long>(active_.size());
#pragma omp parallel num_threads(ctx.threads)
  {
    Neighborhood& hood = hoods[static_cast<size_t>(omp_get_thread_num())];
#pragma omp for schedule(dynamic, ::sph::detail::kSlotChunk)
    for (long a = 0; a < count; ++a) {
      const uint32_t b = active_[a];
      const uint32_t cell = cell_[b];
      if (cell != hood.cell()) {
        hood.gather(ctx.grid, cell, {s.x.data(), s.y.data(), s.z.data(), v, s.density.data()});
      }
      const float bx = bm.x()[b], by = bm.y()[b], bz = bm.z()[b];
      const float* x = hood.field(0);
      const float* y = hood.field(1);
      const float* z = hood.field(2);
      const float* val = hood.field(3);
      const float* rho = hood.field(4);
      const size_t m = hood.padded();
      float sw = 0.0f, svw = 0.0f;
#pragma omp simd reduction(+ : sw, svw)
      for (size_t j = 0; j < m; ++j) {
        const float dx = bx - x[j], dy = by - y[j], dz = bz - z[j];
        const float w = k.w(std::sqrt(dx * dx + dy * dy + dz * dz));
        sw += w;
        svw += (val[j] + rho[j] * (gx * dx + gy * dy + gz * dz)) * w;
      }
      q[b] = sw > 0.0f ? scale * std::max(0.0f, svw / sw) * bm.volume()[b] : 0.0f;
    }
  }
  for (Neighborhood& hood : hoods) hood.invalidate();
}

size_t WallPressure::memory_bytes() const {
  size_t bytes =
      fluid_cells_.capacity() + reach_.capacity() +
      (cell_.capacity() + start_.capacity() + active_.capacity() + pair_start_.capacity()) *
          sizeof(uint32_t) +
      pairs_.capacity() * sizeof(Pair) + head_.capacity() * sizeof(float);
  for (const auto& v : thread_pairs_) bytes += v.capacity() * sizeof(Pair);
  for (const auto& v : thread_w_) bytes += v.capacity() * sizeof(float);
  bytes += grad_start_.capacity() * sizeof(uint32_t) + grads_.capacity() * sizeof(GradPair);
  for (const auto& v : thread_grads_) bytes += v.capacity() * sizeof(GradPair);
  return bytes;
}

}  // namespace sph::detail
