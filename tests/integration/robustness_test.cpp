// The server under stress and at its edges: subscribers that never read, restarts, signals,
// ports already taken, and sphctl with no server at all.
#include <signal.h>

#include <algorithm>

#include "test_session.h"

namespace sph::test {
namespace {

// Steps per second over a wall-clock window, from two status replies.
double measure_step_rate(Session& s, std::chrono::milliseconds window) {
  const auto* a = s.status();
  if (!a) return 0;
  const uint64_t s0 = a->step();
  const auto t0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(window);
  const auto* b = s.status();
  if (!b) return 0;
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return static_cast<double>(b->step() - s0) / dt;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

TEST(Robustness, SubscriberThatNeverReadsDoesNotSlowStepping) {
  ServerProcess server(tiny_args({"--pace", "max"}));
  ASSERT_TRUE(server.ok()) << server.output();
  Session s(server.endpoints());
  // Alternate windows without and with the stuck subscriber, so machine noise hits both.
  std::vector<double> without, with;
  const long rss0 = server.rss_kb();
  for (int round = 0; round < 5; ++round) {
    without.push_back(measure_step_rate(s, 700ms));
    zmq::socket_t stuck = s.subscribe_frames(false, /*hwm=*/1);  // connected, never read
    std::this_thread::sleep_for(100ms);
    with.push_back(measure_step_rate(s, 700ms));
  }
  const double a = median(without), b = median(with);
  RecordProperty("steps_per_s_without", static_cast<int>(a));
  RecordProperty("steps_per_s_with_stuck_subscriber", static_cast<int>(b));
  ASSERT_GT(a, 0);
  // A publisher that waited on the subscriber would stop; the tiny scene runs ~18,000 steps/s
  // since the Verlet lists, where the suite's other tests on the same 2 cores move a 700 ms
  // window's rate by 5-10%.
  EXPECT_GT(b, 0.9 * a) << "without " << a << " steps/s, with a stuck subscriber " << b;
  // PUB drops past the HWM, so memory stays bounded.
  EXPECT_LT(server.rss_kb() - rss0, 50 * 1024) << "RSS grew from " << rss0 << " kB";
}

TEST(Robustness, ClientsReconnectAfterAServerRestart) {
  auto first = std::make_unique<ServerProcess>(tiny_args());
  ASSERT_TRUE(first->ok()) << first->output();
  const ServerEndpoints ep = first->endpoints();
  Session s(ep, 1000ms);
  auto sub = s.subscribe_frames();
  Bytes fb;
  ASSERT_NE(next_frame(sub, fb), nullptr);
  ASSERT_EQ(first->signal_and_wait(SIGTERM, 3000ms), 0);
  first.reset();

  // Same ports again: ZeroMQ reconnects the SUB by itself; the Lazy Pirate client reopens.
  ServerProcess second(
      tiny_args({"--frames", ep.frames, "--events", ep.events, "--control", ep.control}));
  ASSERT_TRUE(second.ok()) << second.output();
  EXPECT_NE(next_frame(sub, fb, 10000ms), nullptr) << "subscriber did not reconnect";
  EXPECT_TRUE(eventually(
      [&] { return s.code_of(protocol::encode_get_status) == wire::ErrorCode_OK; }, 10000ms));
}

TEST(Robustness, SigtermExitsZeroWithinASecond) {
  ServerProcess server(tiny_args());
  ASSERT_TRUE(server.ok()) << server.output();
  Session s(server.endpoints());
  auto sub = s.subscribe_frames();
  Bytes fb;
  ASSERT_NE(next_frame(sub, fb), nullptr);
  double elapsed = 0;
  EXPECT_EQ(server.signal_and_wait(SIGTERM, 3000ms, &elapsed), 0);
  EXPECT_LT(elapsed, 1.0);
}

TEST(Robustness, SigintExitsZero) {
  ServerProcess server(tiny_args());
  ASSERT_TRUE(server.ok()) << server.output();
  EXPECT_EQ(server.signal_and_wait(SIGINT, 3000ms), 0);
}

TEST(Robustness, BatchModeRunsItsStepsAndExits) {
  ServerProcess server(tiny_args({"--steps", "20"}));
  ASSERT_TRUE(server.ok()) << server.output();
  EXPECT_EQ(server.wait(20000ms), 0);
}

TEST(Robustness, BindFailureNamesTheEndpointAndExitsNonZero) {
  ServerProcess first(tiny_args());
  ASSERT_TRUE(first.ok());
  std::string out;
  const auto rc =
      run_program({SPH_SERVER_EXE, "--scene", "tiny", "--control", first.endpoints().control,
                   "--frames", "tcp://127.0.0.1:*", "--events", "tcp://127.0.0.1:*"},
                  10000ms, &out);
  ASSERT_TRUE(rc.has_value());
  EXPECT_NE(*rc, 0);
  EXPECT_NE(out.find(first.endpoints().control), std::string::npos) << out;
  const auto bad =
      run_program({SPH_SERVER_EXE, "--scene", "tiny", "--frames", "nonsense://x"}, 10000ms, &out);
  ASSERT_TRUE(bad.has_value());
  EXPECT_NE(*bad, 0);
  EXPECT_NE(out.find("nonsense://x"), std::string::npos) << out;
}

TEST(Sphctl, NoServerGivesTheTimeoutExitCodeWithoutHanging) {
  // A port we hold bound-but-silent is surely not a server.
  zmq::context_t ctx;
  zmq::socket_t placeholder(ctx, zmq::socket_type::pull);
  placeholder.set(zmq::sockopt::linger, 0);
  placeholder.bind("tcp://127.0.0.1:*");
  const std::string ep = placeholder.get(zmq::sockopt::last_endpoint);
  placeholder.close();
  const auto t0 = std::chrono::steady_clock::now();
  const auto rc = run_program({SPH_CTL_EXE, "--control", ep, "--timeout", "300", "status"}, 5000ms);
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(rc.has_value()) << "sphctl hung";
  EXPECT_EQ(*rc, 3);
  EXPECT_LT(elapsed, 2.0);
}

TEST(Sphctl, CommandsAndExitCodes) {
  ServerProcess server(tiny_args());
  ASSERT_TRUE(server.ok()) << server.output();
  const auto& ep = server.endpoints();
  auto ctl = [&](std::vector<std::string> args, std::string* out = nullptr) {
    std::vector<std::string> argv{SPH_CTL_EXE, "--control", ep.control,  "--events", ep.events,
                                  "--frames",  ep.frames,   "--timeout", "5000"};
    argv.insert(argv.end(), args.begin(), args.end());
    return run_program(argv, 15000ms, out).value_or(-1);
  };
  std::string out;
  EXPECT_EQ(ctl({"hello"}, &out), 0) << out;
  EXPECT_EQ(ctl({"params"}, &out), 0);
  EXPECT_NE(out.find("viscosity"), std::string::npos) << out;
  EXPECT_EQ(ctl({"set", "viscosity=0.7", "gravity=0,-5,0"}), 0);
  EXPECT_EQ(ctl({"get", "viscosity"}, &out), 0);
  EXPECT_NE(out.find("0.7"), std::string::npos) << out;
  EXPECT_EQ(ctl({"set", "viscosity=-1"}, &out), 10 + wire::ErrorCode_OUT_OF_RANGE);
  EXPECT_NE(out.find("OUT_OF_RANGE"), std::string::npos) << out;
  EXPECT_EQ(ctl({"set", "bogus=1"}), 10 + wire::ErrorCode_UNKNOWN_PARAM);
  EXPECT_EQ(ctl({"set", "novalue"}), 2);
  EXPECT_EQ(ctl({"pause"}), 0);
  EXPECT_EQ(ctl({"step", "3"}), 0);
  EXPECT_EQ(ctl({"--json", "status"}, &out), 0);
  EXPECT_NE(out.find("\"run_state\": \"Paused\""), std::string::npos) << out;
  EXPECT_EQ(ctl({"resume"}), 0);
  EXPECT_EQ(ctl({"reset"}), 0);
  EXPECT_EQ(ctl({"scenes"}, &out), 0);
  EXPECT_NE(out.find("tiny (current)"), std::string::npos) << out;
  EXPECT_EQ(ctl({"load", "no_such_scene"}), 10 + wire::ErrorCode_SCENE_ERROR);
  EXPECT_EQ(ctl({"color", "pressure"}), 0);
  EXPECT_EQ(ctl({"watch", "--count", "3", "--idle", "5000"}, &out), 0);
  EXPECT_NE(out.find("frame"), std::string::npos) << out;
}

}  // namespace
}  // namespace sph::test
