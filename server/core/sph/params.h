// Simulation parameters: one registry declares every parameter once (name, unit, range,
// default, description, when it may change). Validation, the wire protocol, sphctl and the
// viewer's sliders are all driven by this declaration.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "sph/result.h"
#include "sph/vec3.h"

namespace sph {

enum class SolverKind : uint8_t { kMuller2003 };

std::string_view solver_name(SolverKind kind);

// The values a simulation runs with. Plain data: copy it, compare it, hand it to a step.
struct Params {
  SolverKind solver = SolverKind::kMuller2003;
  double particle_spacing = 0.02;  // [m] lattice spacing of the seeded fluid
  double smoothing_ratio = 2.0;    // [-] h / spacing
  double rest_density = 1000.0;    // [kg/m^3] rho0
  double stiffness = 1000.0;       // [m^2/s^2] k in p = k (rho - rho0)
  // [-] factor on negative pressures: 1 is Müller 2003 exactly (p = k (rho - rho0) everywhere);
  // 0 clamps them, the usual free-surface treatment (Becker & Teschner 2007, sec. 3): the
  // density deficiency of surface particles is a kernel-truncation artefact, not tension.
  double negative_pressure_scale = 0.0;
  double viscosity = 0.5;  // [Pa s] mu
  Vec3 gravity = {0.0, -9.81, 0.0};
  double time_step = 4e-4;        // [s]
  double wall_restitution = 0.3;  // [-] fraction of normal speed kept at a wall

  double smoothing_length() const { return particle_spacing * smoothing_ratio; }
  // m = rho0 * spacing^3, so a resting lattice at the spacing has density ~rho0.
  double particle_mass() const {
    return rest_density * particle_spacing * particle_spacing * particle_spacing;
  }
  friend bool operator==(const Params&, const Params&) = default;
};

enum class ParamType : uint8_t { kNumber, kVec3, kChoice };

enum class ParamMutability : uint8_t {
  kLive,        // applied between two steps
  kNeedsReset,  // applying it re-seeds the scene (the simulation restarts)
  kReadOnly,    // derived from other parameters; reported, never set
};

using ParamValue = std::variant<double, Vec3, std::string>;

struct ParamDecl {
  std::string_view name;
  std::string_view unit;  // "" for dimensionless
  std::string_view description;
  ParamType type;
  double min;  // inclusive; for kVec3 it bounds each component
  double max;  // inclusive
  ParamValue default_value;
  ParamMutability mutability;
  std::span<const std::string_view> choices;  // kChoice only
};

std::string_view param_type_name(ParamType type);
std::string_view param_mutability_name(ParamMutability m);

// Every parameter, in a fixed order (the order of the README table and the viewer's panel).
std::span<const ParamDecl> param_decls();
const ParamDecl* find_param(std::string_view name);

// The current value of a declared parameter.
ParamValue get_param(const Params& params, const ParamDecl& decl);
std::string format_param_value(const ParamValue& value);

struct ParamUpdate {
  std::string name;
  ParamValue value;
};

// Validates the whole batch against the registry and returns base with every update applied,
// or the first error (naming the parameter, the value and the allowed range). All-or-nothing:
// on error nothing is applied. Read-only parameters are rejected with kReadOnly.
Result<Params> apply_param_updates(const Params& base, std::span<const ParamUpdate> updates);

// True when going from a to b changes a parameter declared kNeedsReset.
bool needs_reset(const Params& a, const Params& b);

}  // namespace sph
