// Scene loading: the shipped scenes load and seed, and every broken file returns a
// SCENE_ERROR naming the file, the field and why.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "sph/scene.h"
#include "sph/scene_files.h"
#include "test_scenes.h"

namespace {

TEST(Scenes, ShippedScenesLoadAndSeed) {
  const auto names = sph::list_scenes(SPH_TEST_SCENE_DIR);
  for (auto expected : {"dam_break", "drop", "tiny"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
  }
  for (const auto& name : names) {
    auto scene = sph::load_scene(name, SPH_TEST_SCENE_DIR);
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    auto particles = sph::seed_particles(scene.value(), scene.value().params);
    ASSERT_TRUE(particles.ok()) << particles.error().message;
    EXPECT_GT(particles.value().size(), 100u) << name;
    for (size_t i = 0; i < particles.value().size(); ++i) {
      const auto& q = particles.value();
      ASSERT_TRUE(scene.value().domain.contains(q.x[i], q.y[i], q.z[i]))
          << name << " particle " << i << " at " << q.x[i] << "," << q.y[i] << "," << q.z[i];
    }
  }
  auto dam = sph::load_scene("dam_break", SPH_TEST_SCENE_DIR);
  ASSERT_TRUE(dam.ok());
  const size_t n = sph::seed_particles(dam.value(), dam.value().params).value().size();
  EXPECT_GE(n, 20000u);
  EXPECT_LE(n, 40000u);
}

TEST(Scenes, LatticeFillIsExactAndOverlapsSeedOnce) {
  // Two overlapping 0.1 m cubes at spacing 0.01: 1000 + 1000 - 500 shared points.
  auto s = sph::parse_scene(R"({"domain": {"min": [0,0,0], "max": [1,1,1]},
      "blocks": [{"min": [0,0,0], "max": [0.1,0.1,0.1], "velocity": [1,0,0]},
                 {"min": [0.05,0,0], "max": [0.15,0.1,0.1]}],
      "params": {"particle_spacing": 0.01}})",
                            "overlap");
  ASSERT_TRUE(s.ok()) << s.error().message;
  auto p = sph::seed_particles(s.value(), s.value().params);
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p.value().size(), 1500u);
  EXPECT_EQ(p.value().vx[0], 1.0f);
  EXPECT_EQ(p.value().vx.back(), 0.0f);
}

struct BrokenScene {
  const char* text;
  const char* field;  // expected field path in the error
};

TEST(Scenes, BrokenScenesNameTheFieldAndWhy) {
  const BrokenScene cases[] = {
      {"{not json", "(document)"},
      {"[1, 2]", "(document)"},
      {R"({"blocks": [{"min": [0,0,0], "max": [1,1,1]}]})", "domain"},
      {R"({"domain": {"min": [0,0,0], "max": [1,1]}, "blocks": []})", "domain.max"},
      {R"({"domain": {"min": [0,0,0], "max": [1,1,"x"]}, "blocks": []})", "domain.max[2]"},
      {R"({"domain": {"min": [1,0,0], "max": [0,1,1]}, "blocks": []})", "domain"},
      {R"({"domain": {"min": [0,0,0], "max": [1,1,1]}, "blocks": []})", "blocks"},
      {R"({"domain": {"min": [0,0,0], "max": [1,1,1]},
           "blocks": [{"shape": "cone", "min": [0,0,0], "max": [1,1,1]}]})",
       "blocks[0].shape"},
      {R"({"domain": {"min": [0,0,0], "max": [1,1,1]},
           "blocks": [{"shape": "sphere", "center": [0.5,0.5,0.5], "radius": -1}]})",
       "blocks[0].radius"},
      // A shape that is not a string is an error, not an exception.
      {R"({"domain": {"min": [0,0,0], "max": [1,1,1]},
           "blocks": [{"shape": 3, "min": [0,0,0], "max": [1,1,1]}]})",
       "blocks[0].shape"},
      {R"({"domain": {"min": [0,0,0], "max": [1,1,1]}, "blocks": [{"min": [0,0,0], "max": [1,1,1]}],
           "obstacles": [{"min": [0,0,0], "max": [0.5,0.5,0.5]}]})",
       "obstacles[0].shape"},
      {R"({"domain": {"min": [0,0,0], "max": [1,1,1]}, "blocks": [{"min": [0,0,0], "max": [1,1,1]}],
           "obstacles": [{"shape": "box", "min": [0,0,0], "max": [0.5,0.5,0.5], "velocity": [1,0,0]}]})",
       "obstacles[0].velocity"},
      {R"({"domain": {"min": [0,0,0], "max": [1,1,1]}, "blocks": [{"min": [0,0,0], "max": [1,1,1]}],
           "obstacles": [{"shape": "sphere", "center": [5,5,5], "radius": 1}]})",
       "obstacles[0]"},
      {R"({"domain": {"min": [0,0,0], "max": [1,1,1]},
           "blocks": [{"min": [0,0,0], "max": [1,1,1], "colour": 3}]})",
       "blocks[0].colour"},
      {R"({"domain": {"min": [0,0,0], "max": [1,1,1]}, "blocks": [{"min": [0,0,0], "max": [1,1,1]}],
           "gravity": [0, 0, 0]})",
       "gravity"},
      {R"({"domain": {"min": [0,0,0], "max": [1,1,1]}, "blocks": [{"min": [0,0,0], "max": [1,1,1]}],
           "params": {"viscosity": -2}})",
       "params.viscosity"},
      {R"({"domain": {"min": [0,0,0], "max": [1,1,1]}, "blocks": [{"min": [0,0,0], "max": [1,1,1]}],
           "params": {"no_such_param": 1}})",
       "params.no_such_param"},
      {R"({"domain": {"min": [0,0,0], "max": [1,1,1]}, "blocks": [{"min": [0,0,0], "max": [1,1,1]}],
           "params": {"gravity": {"x": 1}}})",
       "params.gravity"},
      {R"({"domain": {"min": [0,0,0], "max": [1,1,1]}, "blocks": [{"min": [2,2,2], "max": [3,3,3]}]})",
       "blocks"},
      {R"({"domain": {"min": [0,0,0], "max": [100,100,100]},
           "blocks": [{"min": [0,0,0], "max": [100,100,100]}], "params": {"particle_spacing": 0.01}})",
       "particle_spacing"},
  };
  for (const BrokenScene& c : cases) {
    auto r = sph::parse_scene(c.text, "broken.json");
    ASSERT_FALSE(r.ok()) << c.text;
    EXPECT_EQ(r.error().code, sph::ErrorCode::kSceneError);
    EXPECT_EQ(r.error().field, c.field) << r.error().message;
    EXPECT_NE(r.error().message.find("broken.json"), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(c.field), std::string::npos) << r.error().message;
  }
}

// A syntax error says where: line and column of the last character the parser read (the end
// of the unexpected "max").
TEST(Scenes, SyntaxErrorsGiveLineAndColumn) {
  auto r = sph::parse_scene(
      "{\n  \"name\": \"x\",\n  \"domain\": {\"min\": [0,0,0] \"max\": [1,1,1]}\n}", "syntax.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, sph::ErrorCode::kSceneError);
  const std::string& m = r.error().message;
  EXPECT_NE(m.find("syntax.json"), std::string::npos) << m;
  EXPECT_NE(m.find("line 3, column 33: syntax error"), std::string::npos) << m;
  EXPECT_EQ(m.find("json.exception"), std::string::npos) << m;
}

// Found by fuzz_scene: a number too large for a double is no parse_error but out_of_range,
// which escaped parse_scene (std::terminate in any caller without a catch-all).
TEST(Scenes, NumberOverflowIsASceneError) {
  auto r = sph::parse_scene(R"({"domain": {"min": [0, 0, 0], "max": [1e400, 1, 1]}})", "big.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, sph::ErrorCode::kSceneError);
  const std::string& m = r.error().message;
  EXPECT_NE(m.find("big.json"), std::string::npos) << m;
  EXPECT_NE(m.find("number overflow"), std::string::npos) << m;
}

TEST(Scenes, FileErrorsNameTheFile) {
  auto missing = sph::load_scene_file("/nonexistent/dir/scene.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, sph::ErrorCode::kSceneError);
  EXPECT_NE(missing.error().message.find("/nonexistent/dir/scene.json"), std::string::npos);

  auto unknown = sph::load_scene("no_such_scene", SPH_TEST_SCENE_DIR);
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("no_such_scene"), std::string::npos);
  EXPECT_FALSE(sph::load_scene("../etc/passwd", SPH_TEST_SCENE_DIR).ok());

  const auto path = std::filesystem::temp_directory_path() / "sph_broken_scene_test.json";
  std::ofstream(path)
      << R"({"domain": {"min": [0,0,0], "max": [1,1,1]}, "blocks": [{"min": [0,0,0]}]})";
  auto broken = sph::load_scene_file(path);
  std::filesystem::remove(path);
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.error().message.find(path.string()), std::string::npos);
  EXPECT_EQ(broken.error().field, "blocks[0].max");
}

}  // namespace
