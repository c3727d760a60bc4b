// Internal helpers shared by the adaptive solvers (not installed): the per-thread gather loop
// of solver_muller2003.cpp as a template, the boundary-neighbour gather, and sums over fixed
// blocks so that every reduction is bitwise independent of the thread count.
// Measured: solver_muller2003.cpp ported onto for_each_fluid ran at 5.7 M particle-steps/s
// instead of 10.4 M (100k particles, 2 threads; GCC 12 emits masked 8-lane loops inside the
// lambda), so Müller keeps its hand-written loop, and WCSPH/DFSPH likely leave a factor ~2 here.
#pragma once

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <initializer_list>
#include <vector>

#include "sph/kernel_cubic_monaghan1992.h"

#include "sph/boundary_akinci2012.h"
#include "sph/neighborhood.h"
#include "sph/solver.h"

namespace sph::detail {

// One fluid and one boundary gather buffer per thread.
struct PassScratch {
  std::vector<Neighborhood> fluid;
  std::vector<Neighborhood> boundary;
  std::vector<double> partial;  // fixed-block partial sums

  void prepare(int threads) {
    fluid.resize(static_cast<size_t>(threads));
    boundary.resize(static_cast<size_t>(threads));
  }
  size_t memory_bytes() const {
    size_t b = partial.capacity() * sizeof(double);
    for (const auto& nb : fluid) b += nb.memory_bytes();
    for (const auto& nb : boundary) b += nb.memory_bytes();
    return b;
  }
};

// Calls fn(i, hood) for every slot i, hood holding the gathered fields of i's 27 cells (the
// first three fields must be x, y, z). Each pass starts with fresh gathers.
template <class Fn>
void for_each_fluid(const SolverContext& ctx, size_t n, PassScratch& ps,
                    std::initializer_list<const float*> fields, Fn&& fn) {
  for (Neighborhood& nb : ps.fluid) nb.invalidate();
  const long count = static_cast<long>(n);
#pragma omp parallel num_threads(ctx.threads)
  {
    Neighborhood& nb = ps.fluid[omp_get_thread_num()];
#pragma omp for schedule(static)
    for (long i = 0; i < count; ++i) {
      const uint32_t cell = ctx.grid.cell_of_slot(i);
      if (cell != nb.cell()) nb.gather(ctx.grid, cell, fields);
      fn(i, nb);
    }
  }
}

// As for_each_fluid, plus the boundary particles around i (fields x, y, z, V_b) as a second
// hood; an empty hood (size() == 0) when the solver runs without boundary particles.
template <class Fn>
void for_each_fluid_and_boundary(const SolverContext& ctx, const ParticleState& s, PassScratch& ps,
                                 std::initializer_list<const float*> fields, Fn&& fn) {
  for (Neighborhood& nb : ps.fluid) nb.invalidate();
  for (Neighborhood& nb : ps.boundary) nb.invalidate();
  const BoundaryModel* bm =
      ctx.boundary != nullptr && ctx.boundary->size() > 0 ? ctx.boundary : nullptr;
  const long count = static_cast<long>(s.size());
#pragma omp parallel num_threads(ctx.threads)
  {
    Neighborhood& nb = ps.fluid[omp_get_thread_num()];
    Neighborhood& bb = ps.boundary[omp_get_thread_num()];
#pragma omp for schedule(static)
    for (long i = 0; i < count; ++i) {
      const uint32_t cell = ctx.grid.cell_of_slot(i);
      if (cell != nb.cell()) nb.gather(ctx.grid, cell, fields);
      if (bm != nullptr) {
        const uint32_t bc = bm->grid().cell_of(s.x[i], s.y[i], s.z[i]);
        if (bc != bb.cell()) bb.gather(bm->grid(), bc, {bm->x(), bm->y(), bm->z(), bm->volume()});
      }
      fn(i, nb, bm != nullptr ? bb.size() : 0, bb);
    }
  }
}

// Akinci et al. 2012 eq. (6) boundary sums around (xi, yi, zi): sum_b V_b W_ib (the density
// term, before the factor rho0) and sum_b V_b grad W_ib (kept for the pressure force). The hood
// holds the boundary fields x, y, z, V_b; bn == 0 means no boundary particles nearby.
struct BoundarySums {
  float volume_w = 0.0f;
  float gx = 0.0f, gy = 0.0f, gz = 0.0f;
};

inline BoundarySums boundary_sums(const CubicKernel& k, const Neighborhood& bb, size_t bn, float xi,
                                  float yi, float zi) {
  BoundarySums out;
  if (bn == 0) return out;
  const float* bx = bb.field(0);
  const float* by = bb.field(1);
  const float* bz = bb.field(2);
  const float* bv = bb.field(3);
  const size_t bm = bb.padded();
  const float h2 = k.h2;
  float sum = 0.0f, gx = 0.0f, gy = 0.0f, gz = 0.0f;
#pragma omp simd reduction(+ : sum, gx, gy, gz)
  for (size_t j = 0; j < bm; ++j) {
    const float dx = xi - bx[j], dy = yi - by[j], dz = zi - bz[j];
    const float r2 = dx * dx + dy * dy + dz * dz;
    const float r = std::sqrt(r2);
    const bool near = r2 < h2;
    sum += bv[j] * k.w(r);
    const float g = bv[j] * k.grad_factor(r);
    gx += near ? g * dx : 0.0f;
    gy += near ? g * dy : 0.0f;
    gz += near ? g * dz : 0.0f;
  }
  out.volume_w = sum;
  out.gx = gx;
  out.gy = gy;
  out.gz = gz;
  return out;
}

// Sum of v[0..n) in fixed blocks: independent of the thread count, bit for bit.
inline double fixed_block_sum(const float* v, size_t n, int threads, std::vector<double>& partial) {
  constexpr size_t kBlock = 4096;
  const size_t blocks = (n + kBlock - 1) / kBlock;
  if (partial.size() < blocks) partial.resize(blocks);
  const long bc = static_cast<long>(blocks);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (long b = 0; b < bc; ++b) {
    double sum = 0;
    const size_t end = std::min(n, static_cast<size_t>(b + 1) * kBlock);
    for (size_t i = static_cast<size_t>(b) * kBlock; i < end; ++i) sum += v[i];
    partial[b] = sum;
  }
  double total = 0;
  for (size_t b = 0; b < blocks; ++b) total += partial[b];
  return total;
}

// Largest |(x, y, z)| over n vectors (max is exact, so any reduction order is deterministic).
inline float max_norm(const float* x, const float* y, const float* z, size_t n, int threads) {
  float m2 = 0.0f;
  const long count = static_cast<long>(n);
#pragma omp parallel for num_threads(threads) schedule(static) reduction(max : m2)
  for (long i = 0; i < count; ++i) {
    const float v2 = x[i] * x[i] + y[i] * y[i] + z[i] * z[i];
    m2 = v2 > m2 ? v2 : m2;  // NaN compares false: ignored (the guard reports it)
  }
  return std::sqrt(m2);
}

}  // namespace sph::detail
