// Checkpoints: N steps, a checkpoint written to a file and read back into a new simulation,
// M more steps equal N + M steps in one run, bit for bit, for every solver and 1 and 2 threads;
// a damaged, truncated, foreign or newer file is refused with an error naming it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "sph/checkpoint_file.h"
#include "test_scenes.h"

namespace {

using sph::ErrorCode;

// A small dam break with walls (boundary particles for the adaptive solvers).
sph::Scene small_dam_break(const std::string& solver_params) {
  return sph::test::box_scene("0,0,0", "0.4,0.3,0.12", "0,0,0", "0.12,0.2,0.12",
                              "\"particle_spacing\": 0.02, " + solver_params);
}

std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("sph_checkpoint_test_" + name);
}

struct SolverCase {
  const char* name;
  std::string params;
};

TEST(Checkpoint, ContinuesBitForBitThroughAFile) {
  const std::vector<SolverCase> cases = {
      {"muller2003", R"("solver": "muller2003", "stiffness": 900, "time_step": 4e-4)"},
      {"wcsph_becker2007", R"("solver": "wcsph_becker2007", "time_step": 1e-3)"},
      // The warm start is what DFSPH carries from step to step.
      {"dfsph_bender2015", R"("solver": "dfsph_bender2015", "time_step": 4e-3, "warm_start": 0.5)"},
      {"pbf_macklin2013", R"("solver": "pbf_macklin2013", "time_step": 0.0166667)"},
  };
  constexpr int kBefore = 25, kAfter = 15;
  for (const SolverCase& c : cases) {
    for (int threads : {1, 2}) {
      SCOPED_TRACE(std::string(c.name) + ", " + std::to_string(threads) + " threads");
      const sph::Scene scene = small_dam_break(c.params);
      // A live change made before the checkpoint must survive it.
      const std::vector<sph::ParamUpdate> live = {{"viscosity", 3.5}};
      auto straight = sph::test::simulation(scene, threads);
      ASSERT_TRUE(straight->set_params(live).ok());
      for (int i = 0; i < kBefore + kAfter; ++i) straight->step();

      auto first = sph::test::simulation(scene, threads);
      ASSERT_TRUE(first->set_params(live).ok());
      for (int i = 0; i < kBefore; ++i) first->step();
      const auto path = temp_file(std::string(c.name) + ".ckpt");
      ASSERT_TRUE(sph::write_checkpoint(path, first->checkpoint()).ok());
      first.reset();

      auto read = sph::read_checkpoint(path);
      std::filesystem::remove(path);
      ASSERT_TRUE(read.ok()) << read.error().message;
      auto resumed = sph::Simulation::restore(read.value(), threads);
      ASSERT_TRUE(resumed.ok()) << resumed.error().message;
      sph::Simulation& r = *resumed.value();
      EXPECT_EQ(r.step_count(), static_cast<uint64_t>(kBefore));
      EXPECT_EQ(r.params(), straight->params());
      EXPECT_EQ(r.params().viscosity, 3.5);
      for (int i = 0; i < kAfter; ++i) r.step();
      EXPECT_EQ(r.step_count(), straight->step_count());
      EXPECT_EQ(r.time(), straight->time());
      EXPECT_EQ(r.state_hash(), straight->state_hash());
    }
  }
}

TEST(Checkpoint, SceneTextReadsBackToTheSameScene) {
  for (const char* name : {"dam_break", "drop", "tiny"}) {
    const sph::Scene s = sph::test::shipped_scene(name);
    const std::string text = sph::scene_to_json(s);
    auto again = sph::parse_scene(text, name);
    ASSERT_TRUE(again.ok()) << again.error().message;
    EXPECT_EQ(sph::scene_to_json(again.value()), text) << name;
    EXPECT_EQ(again.value().params, s.params) << name;
  }
}

std::string file_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void put_bytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

TEST(Checkpoint, BrokenFilesAreRefusedWithTheirNameAndWhy) {
  auto sim = sph::test::simulation(sph::test::shipped_scene("tiny"), 1);
  sim->step();
  const auto good = temp_file("good.ckpt");
  ASSERT_TRUE(sph::write_checkpoint(good, sim->checkpoint()).ok());
  const std::string bytes = file_bytes(good);
  std::filesystem::remove(good);
  ASSERT_GT(bytes.size(), 1000u);

  std::string damaged = bytes;
  damaged[bytes.size() / 2] ^= 0x40;
  std::string newer = bytes;
  newer[8] = 99;  // the u32 version after the 8-byte magic
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"truncated", bytes.substr(0, bytes.size() / 3)},
      {"damaged", damaged},
      {"foreign", "{\"name\": \"not a checkpoint\"}"},
      {"newer", newer},
      {"empty", ""},
  };
  for (const auto& [what, content] : cases) {
    const auto path = temp_file(what + ".ckpt");
    put_bytes(path, content);
    auto r = sph::read_checkpoint(path);
    std::filesystem::remove(path);
    ASSERT_FALSE(r.ok()) << what;
    EXPECT_EQ(r.error().code, ErrorCode::kFileError) << what;
    EXPECT_NE(r.error().message.find(path.string()), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(what == "foreign" || what == "empty" ? "not an sph checkpoint"
                                     : what == "newer"                    ? "newer"
                                                                          : what),
              std::string::npos)
        << r.error().message;
  }
  auto missing = sph::read_checkpoint(temp_file("does_not_exist.ckpt"));
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("cannot open"), std::string::npos);
}

// A write goes to a temporary file first: the one it replaces is whole until the rename.
TEST(Checkpoint, WritesReplaceTheFileWholeAndLeaveNoTemporary) {
  auto sim = sph::test::simulation(sph::test::shipped_scene("tiny"), 1);
  const auto path = temp_file("replace.ckpt");
  ASSERT_TRUE(sph::write_checkpoint(path, sim->checkpoint()).ok());
  for (int i = 0; i < 5; ++i) sim->step();
  ASSERT_TRUE(sph::write_checkpoint(path, sim->checkpoint()).ok());
  auto r = sph::read_checkpoint(path);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value().steps, 5u);
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  std::filesystem::remove(path);
  EXPECT_FALSE(sph::write_checkpoint("/nonexistent/dir/x.ckpt", sim->checkpoint()).ok());
}

}  // namespace
