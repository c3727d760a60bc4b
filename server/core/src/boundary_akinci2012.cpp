#include "sph/boundary_akinci2012.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sph/kernel_cubic_monaghan1992.h"
#include "sph/solver_muller2003.h"

namespace sph {

size_t BoundaryModel::memory_bytes() const {
  return (x_.capacity() + y_.capacity() + z_.capacity() + volume_.capacity()) * sizeof(float) +
         grid_.memory_bytes();
}

// A lattice of about `spacing` on every face of the box, edges and corners once.
void BoundaryModel::sample_box_surface(const Box& b, double spacing) {
  const Vec3 e = b.size();
  const auto cells = [spacing](double len) {
    return std::max(1L, static_cast<long>(std::lround(len / spacing)));
  };
  const long nx = cells(e.x), ny = cells(e.y), nz = cells(e.z);
  for (long k = 0; k <= nz; ++k) {
    for (long j = 0; j <= ny; ++j) {
      const bool edge_jk = k == 0 || k == nz || j == 0 || j == ny;
      // Interior (j, k) rows touch the surface only at i = 0 and i = nx.
      for (long i = 0; i <= nx; i += edge_jk ? 1 : nx) {
        x_.push_back(static_cast<float>(b.min.x + e.x * i / nx));
        y_.push_back(static_cast<float>(b.min.y + e.y * j / ny));
        z_.push_back(static_cast<float>(b.min.z + e.z * k / nz));
      }
    }
  }
}

// Fibonacci lattice: about 4 pi r^2 / spacing^2 evenly spread points.
void BoundaryModel::sample_sphere_surface(const Vec3& c, double r, double spacing) {
  const long n = std::max(12L, std::lround(4.0 * std::numbers::pi * r * r / (spacing * spacing)));
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (long i = 0; i < n; ++i) {
    const double yy = 1.0 - 2.0 * (i + 0.5) / n;
    const double rr = std::sqrt(std::max(0.0, 1.0 - yy * yy));
    const double phi = golden * i;
    x_.push_back(static_cast<float>(c.x + r * rr * std::cos(phi)));
    y_.push_back(static_cast<float>(c.y + r * yy));
    z_.push_back(static_cast<float>(c.z + r * rr * std::sin(phi)));
  }
}

bool BoundaryModel::update(const Box& domain, std::span<const Obstacle> obstacles, double spacing,
                           double h, int threads) {
  if (built_ && domain == domain_ && spacing == spacing_ && h == h_ &&
      std::equal(obstacles.begin(), obstacles.end(), obstacles_.begin(), obstacles_.end())) {
    return false;
  }
  built_ = true;
  domain_ = domain;
  obstacles_.assign(obstacles.begin(), obstacles.end());
  spacing_ = spacing;
  h_ = h;
  x_.clear();
  y_.clear();
  z_.clear();
  // The samples sit 0.6 spacing inside the solid: a fluid particle of the seeded lattice,
  // half a spacing from a flat wall, is then 1.1 spacings from the layer and sees
  // 0.85 rho0 (fluid) + 0.15 rho0 (boundary) = 0.998 rho0 with h = 2 spacings, so the start is
  // at rest. (A layer on the wall plane would give 1.55 rho0, one half a spacing out 1.064.)
  const double in = 0.6 * spacing;
  const Box outer{{domain.min.x - in, domain.min.y - in, domain.min.z - in},
                  {domain.max.x + in, domain.max.y + in, domain.max.z + in}};
  sample_box_surface(outer, spacing);
  Box bounds = outer;
  for (const Obstacle& o : obstacles) {
    if (o.shape == Obstacle::Shape::kBox) {
      const Box& b = o.box;
      const Vec3 e = b.size();
      // Shrunk likewise where the box is thick enough.
      const double ix = e.x > 3 * spacing ? in : 0.0, iy = e.y > 3 * spacing ? in : 0.0,
                   iz = e.z > 3 * spacing ? in : 0.0;
      sample_box_surface(
          {{b.min.x + ix, b.min.y + iy, b.min.z + iz}, {b.max.x - ix, b.max.y - iy, b.max.z - iz}},
          spacing);
    } else {
      sample_sphere_surface(o.center, o.radius > 3 * spacing ? o.radius - in : o.radius, spacing);
    }
    bounds.min = {std::min(bounds.min.x, o.box.min.x), std::min(bounds.min.y, o.box.min.y),
                  std::min(bounds.min.z, o.box.min.z)};
    bounds.max = {std::max(bounds.max.x, o.box.max.x), std::max(bounds.max.y, o.box.max.y),
                  std::max(bounds.max.z, o.box.max.z)};
  }
  const size_t n = x_.size();
  // Surface samples fill few cells of the box: allow several cells per particle.
  grid_.configure(bounds, h, std::max<size_t>(8 * n, size_t{1} << 16));
  grid_.build(x_.data(), y_.data(), z_.data(), n, threads);
  const auto order = grid_.order();
  std::vector<float> tmp(n);
  for (std::vector<float>* a : {&x_, &y_, &z_}) {
    for (size_t k = 0; k < n; ++k) tmp[k] = (*a)[order[k]];
    a->swap(tmp);
  }

  // Akinci 2012 eq. (4): delta_b = sum_k W_bk over boundary neighbours (self included);
  // V_b = 1 / delta_b, and eq. (5): psi_b = rho0 V_b.
  volume_.assign(n, 0.0f);
  const CubicKernel kernel(h);
  const long count = static_cast<long>(n);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (long b = 0; b < count; ++b) {
    NeighborGrid::Range rows[NeighborGrid::kMaxRows];
    const int row_count = grid_.neighbor_rows(grid_.cell_of_slot(b), rows);
    float delta = 0.0f;
    for (int r = 0; r < row_count; ++r) {
      for (uint32_t k = rows[r].begin; k < rows[r].end; ++k) {
        const float dx = x_[b] - x_[k], dy = y_[b] - y_[k], dz = z_[b] - z_[k];
        delta += kernel.w(std::sqrt(dx * dx + dy * dy + dz * dz));
      }
    }
    volume_[b] = delta > 0.0f ? 1.0f / delta : 0.0f;
  }
  return true;
}

void BoundaryModel::enforce(double restitution, ParticleState& s, int threads) const {
  apply_box_walls(domain_, restitution, s, threads);
  if (obstacles_.empty()) return;
  const float e = static_cast<float>(restitution);
  const long n = static_cast<long>(s.size());
#pragma omp parallel for num_threads(threads) schedule(static)
  for (long i = 0; i < n; ++i) {
    for (const Obstacle& o : obstacles_) {
      const double px = s.x[i], py = s.y[i], pz = s.z[i];
      double nx = 0, ny = 0, nz = 0;  // outward normal at the exit point
      if (o.shape == Obstacle::Shape::kSphere) {
        const double dx = px - o.center.x, dy = py - o.center.y, dz = pz - o.center.z;
        const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
        if (!(d < o.radius)) continue;
        if (d > 0) {
          nx = dx / d, ny = dy / d, nz = dz / d;
        } else {
          ny = 1;
        }
        s.x[i] = static_cast<float>(o.center.x + o.radius * nx);
        s.y[i] = static_cast<float>(o.center.y + o.radius * ny);
        s.z[i] = static_cast<float>(o.center.z + o.radius * nz);
      } else {
        const Box& b = o.box;
        if (!(px > b.min.x && px < b.max.x && py > b.min.y && py < b.max.y && pz > b.min.z &&
              pz < b.max.z)) {
          continue;
        }
        // Leave through the nearest face.
        const double gaps[6] = {px - b.min.x, b.max.x - px, py - b.min.y,
                                b.max.y - py, pz - b.min.z, b.max.z - pz};
        const int f = static_cast<int>(std::min_element(gaps, gaps + 6) - gaps);
        const double sign = f % 2 ? 1.0 : -1.0;
        if (f / 2 == 0) {
          nx = sign;
          s.x[i] = static_cast<float>(f % 2 ? b.max.x : b.min.x);
        } else if (f / 2 == 1) {
          ny = sign;
          s.y[i] = static_cast<float>(f % 2 ? b.max.y : b.min.y);
        } else {
          nz = sign;
          s.z[i] = static_cast<float>(f % 2 ? b.max.z : b.min.z);
        }
      }
      // Reflect an inward normal velocity, keeping the fraction e.
      const double vn = s.vx[i] * nx + s.vy[i] * ny + s.vz[i] * nz;
      if (vn < 0) {
        const double c = (1.0 + e) * vn;
        s.vx[i] = static_cast<float>(s.vx[i] - c * nx);
        s.vy[i] = static_cast<float>(s.vy[i] - c * ny);
        s.vz[i] = static_cast<float>(s.vz[i] - c * nz);
      }
    }
  }
}

}  // namespace sph
