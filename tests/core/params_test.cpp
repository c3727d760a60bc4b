// The parameter registry: declarations are complete, and every error path returns its typed
// error, names the parameter and changes nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <vector>

#include "sph/params.h"
#include "sph/solver.h"

namespace {

using sph::ErrorCode;
using sph::Params;
using sph::ParamUpdate;
using sph::Vec3;

TEST(Params, RegistryIsCompleteAndConsistent) {
  std::set<std::string_view> names;
  const Params defaults;
  for (const auto& d : sph::param_decls()) {
    EXPECT_TRUE(names.insert(d.name).second) << "duplicate " << d.name;
    EXPECT_FALSE(d.description.empty()) << d.name;
    EXPECT_LE(d.min, d.max) << d.name;
    EXPECT_EQ(sph::find_param(d.name), &d);
    // The declared default is what a default Params holds.
    EXPECT_EQ(sph::get_param(defaults, d), d.default_value) << d.name;
  }
  for (auto n : {"solver", "particle_spacing", "smoothing_ratio", "rest_density", "stiffness",
                 "viscosity", "gravity", "time_step", "wall_restitution", "particle_mass"}) {
    EXPECT_NE(sph::find_param(n), nullptr) << n;
  }
  EXPECT_EQ(sph::find_param("nope"), nullptr);
}

// Every solver choice of the registry selects the solver of that name.
TEST(Params, EverySolverChoiceBuildsThatSolver) {
  const sph::ParamDecl* decl = sph::find_param("solver");
  ASSERT_NE(decl, nullptr);
  ASSERT_EQ(decl->choices.size(), 4u);
  for (std::string_view choice : decl->choices) {
    const std::vector<ParamUpdate> update = {{"solver", std::string(choice)}};
    auto p = sph::apply_param_updates(Params{}, update);
    ASSERT_TRUE(p.ok()) << choice;
    EXPECT_EQ(sph::solver_name(p.value().solver), choice);
    const auto solver = sph::make_solver(p.value().solver);
    ASSERT_NE(solver, nullptr) << choice;
    EXPECT_EQ(solver->name(), choice);
  }
}

TEST(Params, MassIsDerivedFromDensityAndSpacing) {
  Params p;
  p.rest_density = 1000;
  p.particle_spacing = 0.02;
  EXPECT_DOUBLE_EQ(p.particle_mass(), 1000 * 0.02 * 0.02 * 0.02);
  EXPECT_DOUBLE_EQ(std::get<double>(sph::get_param(p, *sph::find_param("particle_mass"))),
                   p.particle_mass());
}

TEST(Params, ValidBatchAppliesEverything) {
  const Params base;
  const std::vector<ParamUpdate> batch = {
      {"viscosity", 2.0}, {"gravity", Vec3{0, 9.81, 0}}, {"solver", std::string("muller2003")}};
  auto r = sph::apply_param_updates(base, batch);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value().viscosity, 2.0);
  EXPECT_EQ(r.value().gravity, (Vec3{0, 9.81, 0}));
  EXPECT_FALSE(sph::needs_reset(base, r.value()));
  auto s = sph::apply_param_updates(base, std::vector<ParamUpdate>{{"particle_spacing", 0.03}});
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(sph::needs_reset(base, s.value()));
}

struct BadCase {
  const char* what;
  ParamUpdate update;
  ErrorCode code;
};

TEST(Params, EveryErrorIsTypedNamesTheParameterAndChangesNothing) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<BadCase> cases = {
      {"NaN", {"viscosity", nan}, ErrorCode::kInvalidValue},
      {"+inf", {"stiffness", inf}, ErrorCode::kInvalidValue},
      {"-inf", {"time_step", -inf}, ErrorCode::kInvalidValue},
      {"NaN component", {"gravity", Vec3{0, nan, 0}}, ErrorCode::kInvalidValue},
      {"negative viscosity", {"viscosity", -1.0}, ErrorCode::kOutOfRange},
      {"huge time step", {"time_step", 1.0}, ErrorCode::kOutOfRange},
      {"gravity component out of range", {"gravity", Vec3{0, -1e6, 0}}, ErrorCode::kOutOfRange},
      {"unknown name", {"viscosty", 1.0}, ErrorCode::kUnknownParam},
      {"vector for a number", {"viscosity", Vec3{1, 2, 3}}, ErrorCode::kWrongType},
      {"text for a number", {"viscosity", std::string("thick")}, ErrorCode::kWrongType},
      {"number for a vector", {"gravity", 9.81}, ErrorCode::kWrongType},
      {"number for a choice", {"solver", 1.0}, ErrorCode::kWrongType},
      {"unknown choice", {"solver", std::string("magic")}, ErrorCode::kInvalidValue},
      {"read-only", {"particle_mass", 0.01}, ErrorCode::kReadOnly},
      {"fraction for a whole number", {"max_iterations", 2.5}, ErrorCode::kInvalidValue},
      {"same name twice", {"viscosity", 4.0}, ErrorCode::kInvalidValue},
  };
  const Params base;
  for (const BadCase& c : cases) {
    // A valid update first: the batch must still fail as a whole.
    const std::vector<ParamUpdate> batch = {{"viscosity", 3.0}, c.update};
    auto r = sph::apply_param_updates(base, batch);
    ASSERT_FALSE(r.ok()) << c.what;
    EXPECT_EQ(r.error().code, c.code) << c.what << ": " << r.error().message;
    EXPECT_EQ(r.error().field, c.update.name) << c.what;
    EXPECT_NE(r.error().message.find(c.update.name), std::string::npos) << r.error().message;
  }
  // The message names the value and the allowed range.
  auto r = sph::apply_param_updates(base, std::vector<ParamUpdate>{{"viscosity", -1.0}});
  EXPECT_NE(r.error().message.find("-1"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("[0, 10000]"), std::string::npos) << r.error().message;
  // Whole numbers are taken as they are, fractions are refused (not rounded).
  auto whole = sph::apply_param_updates(base, std::vector<ParamUpdate>{{"max_iterations", 7.0}});
  ASSERT_TRUE(whole.ok()) << whole.error().message;
  EXPECT_EQ(whole.value().max_iterations, 7.0);
  auto fraction = sph::apply_param_updates(base, std::vector<ParamUpdate>{{"max_iterations", 2.5}});
  ASSERT_FALSE(fraction.ok());
  EXPECT_NE(fraction.error().message.find("whole number"), std::string::npos);
  auto twice = sph::apply_param_updates(
      base, std::vector<ParamUpdate>{{"viscosity", 3.0}, {"viscosity", 4.0}});
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.error().message.find("twice"), std::string::npos) << twice.error().message;
}

TEST(Params, AssignmentsReadByTheDeclaredType) {
  auto n = sph::parse_param_assignment("viscosity=1.5e1");
  ASSERT_TRUE(n.ok()) << n.error().message;
  EXPECT_EQ(std::get<double>(n.value().value), 15.0);
  auto v = sph::parse_param_assignment("gravity=0,-9.81,+1");
  ASSERT_TRUE(v.ok()) << v.error().message;
  EXPECT_EQ(std::get<Vec3>(v.value().value).y, -9.81);
  EXPECT_EQ(std::get<Vec3>(v.value().value).z, 1.0);
  auto c = sph::parse_param_assignment("solver=pbf_macklin2013");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(std::get<std::string>(c.value().value), "pbf_macklin2013");
  const std::vector<std::pair<const char*, ErrorCode>> bad = {
      {"viscosity", ErrorCode::kInvalidValue},    {"=1", ErrorCode::kInvalidValue},
      {"viscosity=0x10", ErrorCode::kWrongType},  {"viscosity=1.5x", ErrorCode::kWrongType},
      {"viscosity=", ErrorCode::kWrongType},      {"gravity=0,1", ErrorCode::kWrongType},
      {"gravity=0,1,2,3", ErrorCode::kWrongType}, {"gravity=a,b,c", ErrorCode::kWrongType},
  };
  for (const auto& [text, code] : bad) {
    auto r = sph::parse_param_assignment(text);
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_EQ(r.error().code, code) << text << ": " << r.error().message;
  }
  EXPECT_EQ(sph::parse_param_assignment("nope=1").error().code, ErrorCode::kUnknownParam);
}

}  // namespace
