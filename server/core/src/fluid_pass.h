// Internal helpers shared by the adaptive solvers (not installed): the per-thread gather loop
// of solver_muller2003.cpp as a template, the boundary-neighbour gather, and sums over fixed
// blocks so that every reduction is bitwise independent of the thread count.
#pragma once

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <initializer_list>
#include <type_traits>
#include <vector>

#include "sph/kernel_cubic_monaghan1992.h"

#include "loop_schedule.h"
#include "sph/boundary_akinci2012.h"
#include "sph/neighborhood.h"
#include "sph/params.h"
#include "sph/solver.h"
#include "sph/solver_muller2003.h"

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

// Why the slot loops below copy fn and carry these attributes (GCC 12, -O3 -march=native).
// Every `omp simd` reduction loop starts with .GOMP_SIMD_LANE, a call that loop-invariant
// motion must not move, and past it no load that could fault is hoisted: the solver lambdas'
// constants, captured by reference (h2, mass, k.inv_h), are loaded in every iteration.
// - Out of line (a lambda this size is not inlined), the constant's address is itself loaded
//   from the closure in the loop: the WCSPH density loop gathered h2, k.inv_h and k.k with
//   vgatherqps from 8 equal addresses (2x slower), and the force loop was not vectorised at all
//   ("not suitable for gather load"; 4.5x slower than the same loop hand-written).
// - flatten inlines fn into a local copy of the closure, which SRA splits into registers, so
//   the addresses are invariant and the loads become broadcasts.
// - no-tree-sink: otherwise a load used only where `near` holds (DFSPH's vol0) is sunk into
//   that branch, and GCC 12 cannot vectorise a masked load from an invariant address.
// A constant read in only one arm of ?: is still a conditional load: copy it to a local
// before the loop.
#define SPH_SLOT_LOOP [[gnu::flatten, gnu::optimize("no-tree-sink")]]

template <class Fn>
SPH_SLOT_LOOP void fluid_slots(const SolverContext& ctx, ChunkQueue& queue, long count,
                               Neighborhood& nb, std::initializer_list<const float*> fields,
                               const Fn& shared) {
  const Fn fn = shared;
  take_chunks(queue, [&](long c) {
    const auto end = static_cast<long>(chunk_end(c, static_cast<size_t>(count)));
    for (auto i = static_cast<long>(chunk_begin(c)); i < end; ++i) {
      const uint32_t cell = ctx.grid.cell_of_slot(i);
      if (cell != nb.cell()) nb.gather(ctx.grid, cell, fields);
      fn(i, nb);
    }
  });
}

// Which boundary fields a pass gathers into its boundary hood: x, y, z, V_b always, then the
// solver's extra array (slot order) as field 4 when given, then the samples' velocities when
// asked for (fields 4-6, or 5-7 after an extra).
struct BoundaryFields {
  const float* extra = nullptr;
  bool velocity = false;
  size_t velocity_field() const { return extra != nullptr ? 5 : 4; }
};

inline void gather_boundary(const BoundaryModel& bm, uint32_t cell, BoundaryFields f,
                            Neighborhood& bb) {
  const NeighborGrid& g = bm.grid();
  if (f.extra != nullptr && f.velocity) {
    bb.gather(g, cell, {bm.x(), bm.y(), bm.z(), bm.volume(), f.extra, bm.vx(), bm.vy(), bm.vz()});
  } else if (f.extra != nullptr) {
    bb.gather(g, cell, {bm.x(), bm.y(), bm.z(), bm.volume(), f.extra});
  } else if (f.velocity) {
    bb.gather(g, cell, {bm.x(), bm.y(), bm.z(), bm.volume(), bm.vx(), bm.vy(), bm.vz()});
  } else {
    bb.gather(g, cell, {bm.x(), bm.y(), bm.z(), bm.volume()});
  }
}

template <class Fn>
SPH_SLOT_LOOP void fluid_and_boundary_slots(const SolverContext& ctx, ChunkQueue& queue,
                                            const ParticleState& s, const BoundaryModel* bm,
                                            Neighborhood& nb, Neighborhood& bb,
                                            std::initializer_list<const float*> fields,
                                            BoundaryFields boundary_fields, const Fn& shared) {
  const Fn fn = shared;
  const long count = static_cast<long>(s.size());
  take_chunks(queue, [&](long c) {
    const auto end = static_cast<long>(chunk_end(c, static_cast<size_t>(count)));
    for (auto i = static_cast<long>(chunk_begin(c)); i < end; ++i) {
      const uint32_t cell = ctx.grid.cell_of_slot(i);
      if (cell != nb.cell()) nb.gather(ctx.grid, cell, fields);
      if (bm != nullptr) {
        const uint32_t bc = bm->grid().cell_of(s.x[i], s.y[i], s.z[i]);
        if (bc != bb.cell()) gather_boundary(*bm, bc, boundary_fields, bb);
      }
      fn(i, nb, bm != nullptr ? bb.size() : 0, bb);
    }
  });
}

template <class Fn>
SPH_SLOT_LOOP void boundary_slots(ChunkQueue& queue, const ParticleState& s,
                                  const BoundaryModel* bm, Neighborhood& bb, bool velocity,
                                  const Fn& shared) {
  const Fn fn = shared;
  const long count = static_cast<long>(s.size());
  take_chunks(queue, [&](long c) {
    const auto end = static_cast<long>(chunk_end(c, static_cast<size_t>(count)));
    for (auto i = static_cast<long>(chunk_begin(c)); i < end; ++i) {
      if (bm != nullptr) {
        const uint32_t bc = bm->grid().cell_of(s.x[i], s.y[i], s.z[i]);
        if (bc != bb.cell()) gather_boundary(*bm, bc, BoundaryFields{nullptr, velocity}, bb);
      }
      fn(i, bm != nullptr ? bb.size() : 0, bb);
    }
  });
}
#undef SPH_SLOT_LOOP

// Calls fn(i, hood) for every slot i, hood holding the gathered fields of i's 27 cells (the
// first three fields must be x, y, z). Each pass starts with fresh gathers. Every thread calls
// its own copy of fn, so capture by reference.
template <class Fn>
void for_each_fluid(const SolverContext& ctx, size_t n, PassScratch& ps,
                    std::initializer_list<const float*> fields, const Fn& fn) {
  static_assert(std::is_trivially_copyable_v<Fn>,
                "fn is copied per thread: capture only references or trivially copyable values");
  for (Neighborhood& nb : ps.fluid) nb.invalidate();
  const long count = static_cast<long>(n);
  ChunkQueue queue;
  queue.reset(chunk_count(n), ctx.threads);
#pragma omp parallel num_threads(ctx.threads)
  fluid_slots(ctx, queue, count, ps.fluid[omp_get_thread_num()], fields, fn);
}

// As for_each_fluid, plus the boundary particles around i (fields x, y, z, V_b and those
// boundary_fields asks for) as a second hood; an empty hood (size() == 0) when the solver runs
// without boundary particles.
template <class Fn>
void for_each_fluid_and_boundary(const SolverContext& ctx, const ParticleState& s, PassScratch& ps,
                                 std::initializer_list<const float*> fields, const Fn& fn,
                                 BoundaryFields boundary_fields = {}) {
  static_assert(std::is_trivially_copyable_v<Fn>,
                "fn is copied per thread: capture only references or trivially copyable values");
  for (Neighborhood& nb : ps.fluid) nb.invalidate();
  for (Neighborhood& nb : ps.boundary) nb.invalidate();
  const BoundaryModel* bm =
      ctx.boundary != nullptr && ctx.boundary->size() > 0 ? ctx.boundary : nullptr;
  ChunkQueue queue;
  queue.reset(chunk_count(s.size()), ctx.threads);
#pragma omp parallel num_threads(ctx.threads)
  fluid_and_boundary_slots(ctx, queue, s, bm, ps.fluid[omp_get_thread_num()],
                           ps.boundary[omp_get_thread_num()], fields, boundary_fields, fn);
}

// As for_each_fluid_and_boundary without the fluid hood, for a solver that keeps its own
// fluid neighbour lists: fn(i, bn, boundary hood). With velocity, the hood also holds the
// boundary's velocities as fields 4, 5, 6.
template <class Fn>
void for_each_boundary(const SolverContext& ctx, const ParticleState& s, PassScratch& ps,
                       bool velocity, const Fn& fn) {
  static_assert(std::is_trivially_copyable_v<Fn>,
                "fn is copied per thread: capture only references or trivially copyable values");
  for (Neighborhood& nb : ps.boundary) nb.invalidate();
  const BoundaryModel* bm =
      ctx.boundary != nullptr && ctx.boundary->size() > 0 ? ctx.boundary : nullptr;
  ChunkQueue queue;
  queue.reset(chunk_count(s.size()), ctx.threads);
#pragma omp parallel num_threads(ctx.threads)
  boundary_slots(queue, s, bm, ps.boundary[omp_get_thread_num()], velocity, fn);
}

// Float constants of the non-pressure terms both adaptive solvers gather: Morris et al. 1997
// eq. (8) viscosity a_i = 2 (d+2) nu sum_j (m_j/rho_j) (v_ij . x_ij) / (r^2 + 0.01 h_M^2)
// grad W_ij with d = 3, nu = mu / rho0 and h_M = h / 2 (visc_c = 10 nu, eps_visc = 0.01 h_M^2);
// XSPH (Monaghan 1989) dv_i = eps sum_j (m_j/rho_j) (v_j - v_i) W_ij; and gravity.
struct NonPressureTerms {
  float visc_c, eps_visc, xsph, gx, gy, gz;
  NonPressureTerms(const Params& p, const CubicKernel& k)
      : visc_c(static_cast<float>(10.0 * p.viscosity / p.rest_density)),
        eps_visc(0.01f * (0.5f * k.h) * (0.5f * k.h)),
        xsph(static_cast<float>(p.xsph)),
        gx(static_cast<float>(p.gravity.x)),
        gy(static_cast<float>(p.gravity.y)),
        gz(static_cast<float>(p.gravity.z)) {}
};

// Akinci et al. 2012 eq. (6) boundary sums around (xi, yi, zi): sum_b V_b W_ib (the density
// term, before the factor rho0) and sum_b V_b grad W_ib (kept for the pressure force). The hood
// holds the boundary fields x, y, z, V_b; bn == 0 means no boundary particles nearby.
struct BoundarySums {
  float volume_w = 0.0f;
  float gx = 0.0f, gy = 0.0f, gz = 0.0f;
  int count = 0;  // boundary particles within h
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
  int count = 0;
#pragma omp simd reduction(+ : sum, gx, gy, gz, count)
  for (size_t j = 0; j < bm; ++j) {
    const float dx = xi - bx[j], dy = yi - by[j], dz = zi - bz[j];
    const float r2 = dx * dx + dy * dy + dz * dz;
    const float r = std::sqrt(r2);
    const bool near = r2 < h2;
    count += near ? 1 : 0;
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
  out.count = count;
  return out;
}

// The rows of a boundary hood gathered with velocities: x, y, z, V_b (fields 0-3) and the
// samples' velocities at fields vel, vel + 1, vel + 2; n rows, padding included.
struct BoundaryHoodRows {
  const float *x, *y, *z, *v, *vx, *vy, *vz;
  size_t n;
  BoundaryHoodRows(const Neighborhood& bb, size_t vel)
      : x(bb.field(0)),
        y(bb.field(1)),
        z(bb.field(2)),
        v(bb.field(3)),
        vx(bb.field(vel)),
        vy(bb.field(vel + 1)),
        vz(bb.field(vel + 2)),
        n(bb.padded()) {}
};

// sum_b V_b v_b . grad W_ib around (xi, yi, zi), from a boundary hood gathered with
// velocities (x, y, z, V_b, vx, vy, vz): the moving boundary's share of the velocity
// divergence (Akinci 2012's boundary terms with v_b != 0, as in Bender & Koschier 2017 eq. 9).
inline float boundary_velocity_flux(const CubicKernel& k, const Neighborhood& bb, size_t bn,
                                    float xi, float yi, float zi) {
  if (bn == 0) return 0.0f;
  const BoundaryHoodRows b(bb, 4);
  const float *bx = b.x, *by = b.y, *bz = b.z, *bv = b.v, *vx = b.vx, *vy = b.vy, *vz = b.vz;
  const size_t bm = b.n;
  const float h2 = k.h2;
  float sum = 0.0f;
#pragma omp simd reduction(+ : sum)
  for (size_t j = 0; j < bm; ++j) {
    const float dx = xi - bx[j], dy = yi - by[j], dz = zi - bz[j];
    const float r2 = dx * dx + dy * dy + dz * dz;
    const float g = bv[j] * k.grad_factor(std::sqrt(r2));
    const float f = g * (vx[j] * dx + vy[j] * dy + vz[j] * dz);
    sum += r2 < h2 ? f : 0.0f;
  }
  return sum;
}

struct Gradient {
  float x = 0.0f, y = 0.0f, z = 0.0f;
};

// The boundary's share of the viscous terms, relative to the samples' velocities v_b (Akinci
// et al. 2012 sec. 4.2: the boundary takes part in the fluid's viscosity, each sample weighted
// by its volume as psi_b = rho0 V_b weights it in the density, with v_i - v_b in place of
// v_i - v_j): Morris et al. 1997 eq. (8) as in NonPressureTerms,
//   a_i += visc_c sum_b V_b ((v_i - v_b) . x_ib) / (r^2 + eps_visc) grad W_ib,
// from a boundary hood gathered with velocities (fields vel, vel + 1, vel + 2). visc_c is the
// fluid's times boundary_friction: 1 makes the walls act on i as fluid moving with them would
// (no-slip), 0 is free-slip. A wall at rest then damps the velocity along it too.
inline Gradient boundary_viscosity(const CubicKernel& k, const Neighborhood& bb, size_t bn,
                                   size_t vel, float xi, float yi, float zi, float vxi, float vyi,
                                   float vzi, float visc_c, float eps_visc) {
  Gradient out;
  if (bn == 0) return out;
  const BoundaryHoodRows b(bb, vel);
  const float *bx = b.x, *by = b.y, *bz = b.z, *bv = b.v, *vx = b.vx, *vy = b.vy, *vz = b.vz;
  const size_t bm = b.n;
  const float h2 = k.h2;
  float ax = 0.0f, ay = 0.0f, az = 0.0f;
#pragma omp simd reduction(+ : ax, ay, az)
  for (size_t j = 0; j < bm; ++j) {
    const float dx = xi - bx[j], dy = yi - by[j], dz = zi - bz[j];
    const float r2 = dx * dx + dy * dy + dz * dz;
    const bool near = r2 < h2 && r2 > 0.0f;
    const float rr = near ? r2 : 0.25f * h2;
    const float vdotx = (vxi - vx[j]) * dx + (vyi - vy[j]) * dy + (vzi - vz[j]) * dz;
    const float f = visc_c * bv[j] * vdotx / (rr + eps_visc) * k.grad_factor(std::sqrt(rr));
    ax += near ? f * dx : 0.0f;
    ay += near ? f * dy : 0.0f;
    az += near ? f * dz : 0.0f;
  }
  out.x = ax;
  out.y = ay;
  out.z = az;
  return out;
}

// XSPH against the boundary (Monaghan 1989 with the samples as neighbours of velocity v_b, as
// above): dv_i = c sum_b V_b (v_b - v_i) W(r2), W the solver's kernel as a function of r^2
// (0 beyond its support), from a hood gathered with velocities at field vel.
template <class Weight>
inline Gradient boundary_xsph(const Weight& w, const Neighborhood& bb, size_t bn, size_t vel,
                              float xi, float yi, float zi, float vxi, float vyi, float vzi,
                              float c) {
  Gradient out;
  if (bn == 0) return out;
  const BoundaryHoodRows b(bb, vel);
  const float *bx = b.x, *by = b.y, *bz = b.z, *bv = b.v, *vx = b.vx, *vy = b.vy, *vz = b.vz;
  const size_t bm = b.n;
  float ux = 0.0f, uy = 0.0f, uz = 0.0f;
#pragma omp simd reduction(+ : ux, uy, uz)
  for (size_t j = 0; j < bm; ++j) {
    const float dx = xi - bx[j], dy = yi - by[j], dz = zi - bz[j];
    const float wb = c * bv[j] * w(dx * dx + dy * dy + dz * dz);
    ux += wb * (vx[j] - vxi);
    uy += wb * (vy[j] - vyi);
    uz += wb * (vz[j] - vzi);
  }
  out.x = ux;
  out.y = uy;
  out.z = uz;
  return out;
}

// sum_j f_j grad W_ij over a gathered hood, f_j its field `field`, around (xi, yi, zi): the
// surface normal of Akinci 2013 (f = m/rho) and the walls' pressure push (f = V_b p_b/rho0,
// the boundary hood's boundary_extra field 4).
inline Gradient hood_gradient(const CubicKernel& k, const Neighborhood& hood, size_t field,
                              float xi, float yi, float zi) {
  const float* x = hood.field(0);
  const float* y = hood.field(1);
  const float* z = hood.field(2);
  const float* f = hood.field(field);
  const size_t m = hood.padded();
  const float h2 = k.h2;
  float gx = 0.0f, gy = 0.0f, gz = 0.0f;
#pragma omp simd reduction(+ : gx, gy, gz)
  for (size_t j = 0; j < m; ++j) {
    const float dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
    const float r2 = dx * dx + dy * dy + dz * dz;
    const float g = f[j] * k.grad_factor(std::sqrt(r2));
    const bool near = r2 < h2;
    gx += near ? g * dx : 0.0f;
    gy += near ? g * dy : 0.0f;
    gz += near ? g * dz : 0.0f;
  }
  Gradient out;
  out.x = gx;
  out.y = gy;
  out.z = gz;
  return out;
}

// Largest dt of the adaptive solvers, capped by time_step. h is Monaghan's smoothing length,
// half of our kernel support. sound_speed is 0 for incompressible solvers.
inline double adaptive_time_step(const Params& p, double sound_speed, double v_max, double a_max) {
  const double h = 0.5 * p.smoothing_length();
  double dt = p.time_step;
  // Becker & Teschner 2007 sec. 3.3 (after Monaghan 1992): CFL dt <= lambda h / (c + v_max).
  const double speed = sound_speed + v_max;
  if (speed > 0) dt = std::min(dt, p.cfl_number * h / speed);
  // Force limit dt <= 0.25 sqrt(h / a_max).
  if (a_max > 0) dt = std::min(dt, 0.25 * std::sqrt(h / a_max));
  // Viscous diffusion limit dt <= 0.125 h^2 / nu (Morris et al. 1997, eq. 13).
  const double nu = p.viscosity / p.rest_density;
  if (nu > 0) dt = std::min(dt, 0.125 * h * h / nu);
  return dt;
}

// The last resort behind the boundary forces, after the positions moved by dt: no particle
// ends a step outside the walls (or inside an obstacle where it stands at the step's end).
inline void keep_inside(const SolverContext& ctx, ParticleState& s, double dt) {
  if (ctx.boundary != nullptr) {
    ctx.boundary->enforce(ctx.params.wall_restitution, s, ctx.threads, dt);
  } else {
    apply_box_walls(ctx.domain, ctx.params.wall_restitution, s, ctx.threads);
  }
}

// Sum of v[0..n) in fixed blocks: independent of the thread count, bit for bit.
inline double fixed_block_sum(const float* v, size_t n, int threads, std::vector<double>& partial) {
  constexpr size_t kBlock = 4096;
  const size_t blocks = (n + kBlock - 1) / kBlock;
  if (partial.size() < blocks) partial.resize(blocks);
  const long bc = static_cast<long>(blocks);
#pragma omp parallel for num_threads(threads) schedule(dynamic)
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
#pragma omp parallel for num_threads(threads) schedule(dynamic, ::sph::detail::kSlotChunk) \
    reduction(max                                                                          \
              : m2)
  for (long i = 0; i < count; ++i) {
    const float v2 = x[i] * x[i] + y[i] * y[i] + z[i] * z[i];
    m2 = v2 > m2 ? v2 : m2;  // NaN compares false: ignored (the guard reports it)
  }
  return std::sqrt(m2);
}

}  // namespace sph::detail
