#include "sph/simulation.h"
#include "loop_schedule.h"
#include "obstacle_loads.h"

#include <omp.h>

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstring>

namespace sph {

Result<std::unique_ptr<Simulation>> Simulation::create(const Scene& scene, int threads,
                                                       std::unique_ptr<DeviceBackend> device) {
  if (device) {
    if (auto s = device->supports(scene, scene.params); !s) return s.error();
  }
  std::unique_ptr<Simulation> sim(new Simulation());
  sim->scene_ = scene;
  sim->params_ = scene.params;
  sim->set_threads(threads);
  sim->solver_ = make_solver(sim->params_.solver);
  sim->device_ = std::move(device);
  sim->loads_ = std::make_unique<detail::ObstacleLoads>();
  if (auto s = sim->seed(); !s) return s.error();
  return sim;
}

Simulation::~Simulation() = default;

std::vector<Pose> Simulation::poses_at(double t) const {
  std::vector<Pose> out(scene_.obstacles.size());
  for (size_t k = 0; k < out.size(); ++k) {
    const Obstacle& o = scene_.obstacles[k];
    out[k] =
        o.motion.type == Motion::Type::kDriven ? driven_[k] : motion_pose(o.motion, o.middle(), t);
  }
  return out;
}

void Simulation::move_obstacles(double t) {
  if (boundary_.has_moving()) boundary_.move(poses_at(t), threads_);
}

Status Simulation::drive_obstacle(size_t index, std::optional<Vec3> center,
                                  std::optional<Vec3> velocity) {
  const std::string field = "obstacles[" + std::to_string(index) + "]";
  if (index >= scene_.obstacles.size()) {
    return Error{ErrorCode::kInvalidValue,
                 "no obstacle " + std::to_string(index) + " (the scene has " +
                     std::to_string(scene_.obstacles.size()) + ")",
                 field};
  }
  const Obstacle& o = scene_.obstacles[index];
  if (o.motion.type != Motion::Type::kDriven) {
    return Error{ErrorCode::kInvalidState, field + " is not driven (its motion is prescribed)",
                 field};
  }
  const auto finite = [](const Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
  };
  if ((center && !finite(*center)) || (velocity && !finite(*velocity))) {
    return Error{ErrorCode::kInvalidValue, field + ": position and velocity must be finite", field};
  }
  if (center && !scene_.domain.contains(center->x, center->y, center->z)) {
    return Error{ErrorCode::kOutOfRange, field + ": the centre must lie inside the domain", field};
  }
  Pose& p = driven_[index];
  if (center) {
    const Vec3 m = o.middle();
    p.offset = {center->x - m.x, center->y - m.y, center->z - m.z};
  }
  if (velocity) p.velocity = *velocity;
  return Ok{};
}

void Simulation::set_threads(int threads) {
  threads_ = threads > 0 ? threads : std::max(1, omp_get_max_threads());
}

Status Simulation::seed() {
  auto seeded = seed_particles(scene_, params_);
  if (!seeded) return seeded.error();
  state_ = std::move(seeded).value();
  host_stale_ = false;
  solver_->resize(state_.size());
  if (auto s = upload_state(); !s) return s.error();
  driven_.assign(scene_.obstacles.size(), Pose{});
  time_ = 0;
  steps_ = 0;
  stats_ = StepStats{};
  stats_.particles = static_cast<uint32_t>(state_.size());
  prepare_emitters(/*fresh=*/true);
  return Ok{};
}

Status Simulation::upload_state() {
  if (!device_) return Ok{};
  return device_->upload(params_, scene_.domain, state_);
}

void Simulation::refresh_host() const {
  device_->download(state_);
  host_stale_ = false;
}

void Simulation::prepare_emitters(bool fresh) {
  const double s = params_.particle_spacing;
  const Box& d = scene_.domain;
  // As seed_particles: no point within a quarter spacing of a wall, none in an obstacle.
  const double inset = 0.25 * s;
  const Box inner{{d.min.x + inset, d.min.y + inset, d.min.z + inset},
                  {d.max.x - inset, d.max.y - inset, d.max.z - inset}};
  emitter_lattices_.clear();
  emitter_speeds_.clear();
  for (const Emitter& e : scene_.emitters) {
    std::vector<Vec3> points = emitter_lattice(e, s, inner);
    std::erase_if(points, [&](const Vec3& p) {
      for (const Obstacle& o : scene_.obstacles)
        if (o.contains(p.x, p.y, p.z, 0.5 * s)) return true;
      return false;
    });
    emitter_speeds_.push_back(emitter_speed(e, points.size(), s));
    emitter_lattices_.push_back(std::move(points));
  }
  if (emission_.emitters.size() != scene_.emitters.size()) {
    emission_.emitters.assign(scene_.emitters.size(), EmitterState{});
    for (size_t i = 0; i < scene_.emitters.size(); ++i)
      emission_.emitters[i].enabled = scene_.emitters[i].enabled;
  }
  if (fresh) {
    // Seeded particles have ids 0..n-1; emitted ones continue from there.
    for (EmitterState& st : emission_.emitters) st.progress = 0;
    emission_.next_id = static_cast<uint32_t>(state_.size());
    emission_.emitted_total = 0;
    emission_.removed_total = 0;
  }
}

Status Simulation::set_emitter(std::string_view name, bool on) {
  for (size_t i = 0; i < scene_.emitters.size(); ++i) {
    if (scene_.emitters[i].name == name) {
      emission_.emitters[i].enabled = on;
      return Ok{};
    }
  }
  std::string known;
  for (const Emitter& e : scene_.emitters) known += (known.empty() ? "" : ", ") + e.name;
  return Error{ErrorCode::kUnknownEmitter,
               "no emitter named '" + std::string(name) + "' in this scene" +
                   (known.empty() ? " (it has none)" : " (it has " + known + ")"),
               "name"};
}

void Simulation::emit_and_remove(double dt, StepStats& st) {
  if (scene_.emitters.empty() && scene_.sinks.empty()) return;
  const size_t before = state_.size();
  const size_t removed = remove_in_sinks(scene_.sinks, state_);
  uint32_t emitted = 0;
  const float rho0 = static_cast<float>(params_.rest_density);
  const double inset = 0.25 * params_.particle_spacing;
  const Box& d = scene_.domain;
  const Box inner{{d.min.x + inset, d.min.y + inset, d.min.z + inset},
                  {d.max.x - inset, d.max.y - inset, d.max.z - inset}};
  for (size_t i = 0; i < scene_.emitters.size(); ++i) {
    const Emitter& e = scene_.emitters[i];
    const size_t capacity = std::min(e.max_particles, kMaxSceneParticles);
    const EmissionReport r = emit(
        e, emitter_lattices_[i], emitter_speeds_[i], params_.particle_spacing, dt, capacity, rho0,
        inner, emission_.emitters[i], emission_.next_id, state_, emit_scratch_, team_size());
    emitted += r.emitted;
    if (r.capped && st.capped_emitters++ == 0) st.first_capped = static_cast<uint32_t>(i);
  }
  emission_.emitted_total += emitted;
  emission_.removed_total += removed;
  st.emitted = emitted;
  st.removed = static_cast<uint32_t>(removed);
  // The solvers' per-particle arrays follow the new count (DFSPH's warm start restarts).
  if (state_.size() != before) {
    solver_->resize(state_.size());
  } else if (emitted > 0 || removed > 0) {
    solver_->particles_changed();
  }
}

Status Simulation::reset() {
  return seed();
}

Checkpoint Simulation::checkpoint() const {
  Checkpoint c{scene_, params_, particles(), time_, steps_, solver_->save_state(), {}, emission_};
  for (size_t k = 0; k < scene_.obstacles.size(); ++k) {
    if (scene_.obstacles[k].motion.type == Motion::Type::kDriven) c.driven.push_back(driven_[k]);
  }
  return c;
}

Result<std::unique_ptr<Simulation>> Simulation::restore(const Checkpoint& c, int threads,
                                                        std::unique_ptr<DeviceBackend> device) {
  const size_t n = c.particles.size();
  const ParticleState& p = c.particles;
  for (size_t size : {p.y.size(), p.z.size(), p.vx.size(), p.vy.size(), p.vz.size(), p.ax.size(),
                      p.ay.size(), p.az.size(), p.density.size(), p.pressure.size(), p.id.size()}) {
    if (size != n) {
      return Error{ErrorCode::kFileError, "particle arrays of different lengths", "particles"};
    }
  }
  if (device) {
    if (auto s = device->supports(c.scene, c.params); !s) return s.error();
  }
  std::unique_ptr<Simulation> sim(new Simulation());
  sim->scene_ = c.scene;
  sim->params_ = c.params;
  sim->set_threads(threads);
  sim->solver_ = make_solver(c.params.solver);
  sim->loads_ = std::make_unique<detail::ObstacleLoads>();
  sim->driven_.assign(c.scene.obstacles.size(), Pose{});
  size_t next = 0;
  for (size_t k = 0; k < c.scene.obstacles.size(); ++k) {
    if (c.scene.obstacles[k].motion.type != Motion::Type::kDriven) continue;
    if (next >= c.driven.size()) break;
    sim->driven_[k] = c.driven[next++];
  }
  if (next != c.driven.size() ||
      next != static_cast<size_t>(std::count_if(
                  c.scene.obstacles.begin(), c.scene.obstacles.end(),
                  [](const Obstacle& o) { return o.motion.type == Motion::Type::kDriven; }))) {
    return Error{ErrorCode::kFileError, "driven obstacle poses do not match the scene's", "driven"};
  }
  sim->state_ = c.particles;
  sim->solver_->resize(n);
  if (auto s = sim->solver_->load_state(c.solver); !s) return s.error();
  sim->device_ = std::move(device);
  if (auto s = sim->upload_state(); !s) return s.error();
  sim->time_ = c.time;
  sim->steps_ = c.steps;
  sim->stats_.particles = static_cast<uint32_t>(n);
  if (c.emission.emitters.size() != c.scene.emitters.size()) {
    return Error{ErrorCode::kFileError, "emitter state does not match the scene's emitters",
                 "emitters"};
  }
  for (uint32_t id : p.id) {
    if (id >= c.emission.next_id) {
      return Error{ErrorCode::kFileError, "a particle id is not below the next emitted id",
                   "particles"};
    }
  }
  sim->emission_ = c.emission;
  sim->prepare_emitters(/*fresh=*/false);
  sim->stats_.emitted_total = c.emission.emitted_total;
  sim->stats_.removed_total = c.emission.removed_total;
  return sim;
}

Result<Simulation::ParamChange> Simulation::set_params(std::span<const ParamUpdate> updates) {
  // An empty batch changes nothing, not even what a solver carries between steps (resize()
  // below restarts DFSPH's warm start): a restored run with no --set continues bit for bit.
  if (updates.empty()) return ParamChange{};
  auto next = apply_param_updates(params_, updates);
  if (!next) return next.error();
  // A device that cannot run the new parameters (another solver) refuses the whole batch.
  if (device_) {
    if (auto s = device_->supports(scene_, next.value()); !s) return s.error();
  }
  ParamChange change;
  change.reset = needs_reset(params_, next.value());
  if (change.reset) {
    // Seed first: if the new spacing cannot be seeded, nothing changes.
    auto seeded = seed_particles(scene_, next.value());
    if (!seeded) return seeded.error();
    // The device keeps its state if the new one does not fit.
    if (device_) {
      if (auto s = device_->upload(next.value(), scene_.domain, seeded.value()); !s) {
        return s.error();
      }
    }
    state_ = std::move(seeded).value();
    host_stale_ = false;
    driven_.assign(scene_.obstacles.size(), Pose{});
    time_ = 0;
    steps_ = 0;
    stats_ = StepStats{};
    stats_.particles = static_cast<uint32_t>(state_.size());
  }
  // Switching solvers keeps the particle state.
  if (next.value().solver != params_.solver || solver_ == nullptr) {
    solver_ = make_solver(next.value().solver);
  }
  solver_->resize(state_.size());
  params_ = next.value();
  if (device_ && !change.reset) device_->set_params(params_);
  // The lattices follow the spacing; a re-seeded scene starts its emitters afresh.
  prepare_emitters(/*fresh=*/change.reset);
  return change;
}

int Simulation::team_size() const {
  // A thread per kParticlesPerThread particles at most: below that, waking a team costs more
  // than it saves. Results do not depend on the thread count, so this changes only the speed.
  constexpr size_t kParticlesPerThread = 4096;
  const size_t useful = std::max<size_t>(1, state_.size() / kParticlesPerThread);
  return static_cast<int>(std::min<size_t>(useful, static_cast<size_t>(threads_)));
}

void Simulation::sort_by_cell() {
  const int team = team_size();
  // The grid covers the particles' bounding box (within the domain), so a few particles in a
  // huge domain do not allocate a huge grid; its cell count is bounded by the particle count.
  const size_t n = state_.size();
  const Box& d = scene_.domain;
  float lo[3] = {static_cast<float>(d.max.x), static_cast<float>(d.max.y),
                 static_cast<float>(d.max.z)};
  float hi[3] = {static_cast<float>(d.min.x), static_cast<float>(d.min.y),
                 static_cast<float>(d.min.z)};
  {
    const long count = static_cast<long>(n);
    float lx = lo[0], ly = lo[1], lz = lo[2], hx = hi[0], hy = hi[1], hz = hi[2];
    const float* x = state_.x.data();
    const float* y = state_.y.data();
    const float* z = state_.z.data();
#pragma omp parallel for num_threads(team) schedule(dynamic, ::sph::detail::kSlotChunk) \
    reduction(min                                                                       \
              : lx, ly, lz) reduction(max                                               \
                                      : hx, hy, hz)
    for (long i = 0; i < count; ++i) {
      // NaN fails every comparison and so widens nothing.
      lx = x[i] < lx ? x[i] : lx;
      ly = y[i] < ly ? y[i] : ly;
      lz = z[i] < lz ? z[i] : lz;
      hx = x[i] > hx ? x[i] : hx;
      hy = y[i] > hy ? y[i] : hy;
      hz = z[i] > hz ? z[i] : hz;
    }
    lo[0] = lx, lo[1] = ly, lo[2] = lz, hi[0] = hx, hi[1] = hy, hi[2] = hz;
  }
  Box bounds = d;
  if (lo[0] <= hi[0] && lo[1] <= hi[1] && lo[2] <= hi[2]) {
    bounds = {{std::max<double>(lo[0], d.min.x), std::max<double>(lo[1], d.min.y),
               std::max<double>(lo[2], d.min.z)},
              {std::min<double>(hi[0], d.max.x), std::min<double>(hi[1], d.max.y),
               std::min<double>(hi[2], d.max.z)}};
  }
  grid_.configure(bounds, solver_->search_radius(params_), 2 * n + 1024);
  grid_.build(state_.x.data(), state_.y.data(), state_.z.data(), n, team);

  // Permute the persistent arrays into slot order (density, pressure and acceleration are
  // recomputed every step and need no permuting).
  const uint32_t* order = grid_.order().data();
  scratch_f_.resize(n);
  // Each thread writes its share of the slots (ChunkQueue), those the solver's passes then
  // give it: what one core wrote the other need not fetch.
  for (std::vector<float>* a :
       {&state_.x, &state_.y, &state_.z, &state_.vx, &state_.vy, &state_.vz}) {
    const float* src = a->data();
    float* dst = scratch_f_.data();
    detail::for_each_slot_chunk(team, n, [&](size_t begin, size_t end) {
      for (size_t k = begin; k < end; ++k) dst[k] = src[order[k]];
    });
    a->swap(scratch_f_);
  }
  // The solver's own per-particle arrays that outlive the sort (a predicting solver's start
  // positions); none for the others.
  for (std::vector<float>* a : solver_->sorted_arrays()) {
    assert(a->size() == n);
    const float* src = a->data();
    float* dst = scratch_f_.data();
    detail::for_each_slot_chunk(team, n, [&](size_t begin, size_t end) {
      for (size_t k = begin; k < end; ++k) dst[k] = src[order[k]];
    });
    a->swap(scratch_f_);
  }
  scratch_u_.resize(n);
  {
    const uint32_t* src = state_.id.data();
    uint32_t* dst = scratch_u_.data();
    detail::for_each_slot_chunk(team, n, [&](size_t begin, size_t end) {
      for (size_t k = begin; k < end; ++k) dst[k] = src[order[k]];
    });
    state_.id.swap(scratch_u_);
  }
}

const StepStats& Simulation::step() {
  const auto t0 = std::chrono::steady_clock::now();
  if (device_) {
    StepStats st;
    device_->step(st, solver_info_);
    host_stale_ = true;
    time_ += st.dt;
    ++steps_;
    st.step_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    stats_ = st;
    return stats_;
  }
  const int team = team_size();
  // Boundary particles are sampled once per spacing / smoothing length (a no-op otherwise).
  const BoundaryModel* boundary = nullptr;
  if (solver_->uses_boundary()) {
    boundary_.update(scene_.domain, scene_.obstacles, params_.particle_spacing,
                     params_.smoothing_length(), threads_);
    boundary = &boundary_;
  }
  const SolverContext ctx{params_, scene_.domain, grid_, team, boundary};
  SolverStepInfo info;
  bool searched = true;
  // Moving obstacles stand where they are at the start of each (sub)step.
  double pose_time = time_;
  if (boundary != nullptr) move_obstacles(pose_time);
  if (const int substeps = solver_->substeps(params_); substeps == 0) {
    searched = solver_->needs_sort(params_, state_.size());
    if (searched) sort_by_cell();
    info = solver_->step(ctx, state_);
  } else {
    // Predict, search the neighbours where the particles will be, solve; per substep. The
    // info adds up dt and iterations, averages the compression and keeps the last neighbours.
    const double dt = params_.time_step / substeps;
    for (int k = 0; k < substeps; ++k) {
      if (boundary != nullptr && k > 0) move_obstacles(pose_time = time_ + info.dt);
      solver_->predict(params_, scene_.domain, state_, dt, team);
      sort_by_cell();
      const SolverStepInfo sub = solver_->step(ctx, state_);
      info.dt += sub.dt;
      info.avg_neighbors = sub.avg_neighbors;
      info.avg_compression += sub.avg_compression / substeps;
      info.density_iterations += sub.density_iterations;
      info.density_residual += sub.density_residual / substeps;
    }
  }
  solver_info_ = info;
  if (params_.velocity_damping > 0) {
    // Linear drag dv/dt = -zeta v over the step, exactly: a settling aid, off by default.
    const float f = static_cast<float>(std::exp(-params_.velocity_damping * info.dt));
    const long count = static_cast<long>(state_.size());
#pragma omp parallel for simd num_threads(team) schedule(dynamic, ::sph::detail::kSlotChunk)
    for (long i = 0; i < count; ++i) {
      state_.vx[i] *= f;
      state_.vy[i] *= f;
      state_.vz[i] *= f;
    }
  }
  // The loads of the step, where the obstacles stood during it.
  std::vector<ObstacleLoad> loads;
  if (boundary != nullptr && !scene_.obstacles.empty()) {
    loads_->compute(params_, grid_, state_, boundary_, poses_at(pose_time), team, loads);
  }
  // Driven obstacles move on at their velocity.
  for (size_t k = 0; k < driven_.size(); ++k) {
    Pose& p = driven_[k];
    p.offset = {p.offset.x + p.velocity.x * info.dt, p.offset.y + p.velocity.y * info.dt,
                p.offset.z + p.velocity.z * info.dt};
  }
  time_ += info.dt;
  ++steps_;

  StepStats st;
  emit_and_remove(info.dt, st);
  st.emitted_total = emission_.emitted_total;
  st.removed_total = emission_.removed_total;

  // Statistics and the blow-up guard: fixed blocks of slots summed in parallel, then combined
  // in block order, so the result is bitwise identical for any thread count.
  st.dt = info.dt;
  st.avg_neighbors = info.avg_neighbors;
  st.neighbor_search = searched;
  st.particles = static_cast<uint32_t>(state_.size());
  st.obstacle_loads = std::move(loads);
  const size_t n = state_.size();
  const size_t blocks = (n + kStatsBlock - 1) / kStatsBlock;
  block_stats_.resize(blocks);
  const long block_count = static_cast<long>(blocks);
#pragma omp parallel for num_threads(team) schedule(dynamic)
  for (long b = 0; b < block_count; ++b) {
    block_stats_[b] = summarize_block(static_cast<size_t>(b) * kStatsBlock,
                                      std::min(n, static_cast<size_t>(b + 1) * kStatsBlock));
  }
  double err_sum = 0, err_max = 0, v2_sum = 0, v2_max = 0;
  for (const BlockStats& bs : block_stats_) {
    err_sum += bs.err_sum;
    err_max = std::max(err_max, bs.err_max);
    v2_sum += bs.v2_sum;
    v2_max = std::max(v2_max, bs.v2_max);
    if (bs.nonfinite && st.nonfinite_count == 0) st.first_nonfinite = bs.first_nonfinite;
    if (bs.outside && st.outside_count == 0) st.first_outside = bs.first_outside;
    st.nonfinite_count += bs.nonfinite;
    st.outside_count += bs.outside;
  }
  const size_t finite = n - st.nonfinite_count;
  st.avg_density_error = finite ? err_sum / finite : 0.0;
  st.max_density_error = err_max;
  st.max_speed = std::sqrt(v2_max);
  st.kinetic_energy = 0.5 * params_.particle_mass() * v2_sum;
  st.step_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  stats_ = st;
  return stats_;
}

Simulation::BlockStats Simulation::summarize_block(size_t begin, size_t end) const {
  const double inv_rho0 = 1.0 / params_.rest_density;
  const Box& d = scene_.domain;
  const float lo[3] = {static_cast<float>(d.min.x), static_cast<float>(d.min.y),
                       static_cast<float>(d.min.z)};
  const float hi[3] = {static_cast<float>(d.max.x), static_cast<float>(d.max.y),
                       static_cast<float>(d.max.z)};
  BlockStats bs;
  for (size_t i = begin; i < end; ++i) {
    const float x = state_.x[i], y = state_.y[i], z = state_.z[i];
    const float vx = state_.vx[i], vy = state_.vy[i], vz = state_.vz[i];
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || !std::isfinite(vx) ||
        !std::isfinite(vy) || !std::isfinite(vz)) {
      if (bs.nonfinite++ == 0) bs.first_nonfinite = state_.id[i];
      continue;
    }
    if (x < lo[0] || x > hi[0] || y < lo[1] || y > hi[1] || z < lo[2] || z > hi[2]) {
      if (bs.outside++ == 0) bs.first_outside = state_.id[i];
    }
    const double err = state_.density[i] * inv_rho0 - 1.0;
    bs.err_sum += err;
    bs.err_max = std::max(bs.err_max, std::abs(err));
    const double v2 = double(vx) * vx + double(vy) * vy + double(vz) * vz;
    bs.v2_sum += v2;
    bs.v2_max = std::max(bs.v2_max, v2);
  }
  return bs;
}

uint64_t Simulation::state_hash() const {
  if (host_stale_) refresh_host();
  uint64_t h = 1469598103934665603ull;
  const auto mix = [&h](const void* data, size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < bytes; ++i) {
      h ^= p[i];
      h *= 1099511628211ull;
    }
  };
  for (const std::vector<float>* a :
       {&state_.x, &state_.y, &state_.z, &state_.vx, &state_.vy, &state_.vz}) {
    mix(a->data(), a->size() * sizeof(float));
  }
  mix(state_.id.data(), state_.id.size() * sizeof(uint32_t));
  return h;
}

double Simulation::memory_bytes_per_particle() const {
  if (device_) {
    return state_.size() ? static_cast<double>(device_->memory_bytes()) / state_.size() : 0.0;
  }
  size_t bytes = 0;
  const ParticleState& s = state_;
  for (const std::vector<float>* a : {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.ax, &s.ay, &s.az,
                                      &s.density, &s.pressure, &scratch_f_}) {
    bytes += a->capacity() * sizeof(float);
  }
  bytes += (state_.id.capacity() + scratch_u_.capacity()) * sizeof(uint32_t);
  bytes += grid_.memory_bytes() + solver_->memory_bytes();
  if (solver_->uses_boundary()) bytes += boundary_.memory_bytes();
  return state_.size() ? static_cast<double>(bytes) / state_.size() : 0.0;
}

}  // namespace sph
