// Realtime pacing (issue #5, substeps): the server takes as many solver steps as their time
// steps need, so simulated time follows the wall clock when the machine keeps up, and the
// stats report the ratio (realtime_ratio) when it does not.
#include "test_session.h"

namespace sph::test {
namespace {

struct Advance {
  double sim_per_wall = 0;  // measured from two status replies
  double reported = 0;      // stats.realtime_ratio of the second reply
};

// Waits `settle`, then measures simulated seconds per wall second over `window`.
Advance measure(Session& s, std::chrono::milliseconds settle, std::chrono::milliseconds window) {
  std::this_thread::sleep_for(settle);
  const auto* a = s.status();
  if (a == nullptr) return {};
  const double t0 = a->sim_time();
  const auto w0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(window);
  const auto* b = s.status();
  if (b == nullptr || b->stats() == nullptr) return {};
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  const Advance r{(b->sim_time() - t0) / wall, b->stats()->realtime_ratio()};
  ::testing::Test::RecordProperty("sim_per_wall_x1000", static_cast<int>(1000 * r.sim_per_wall));
  return r;
}

// tiny (768 particles) steps far faster than realtime: paced, it runs at 1x.
TEST(Pacing, RealtimeFollowsTheWallClockWhenTheMachineKeepsUp) {
  ServerProcess server(tiny_args({"--pace", "realtime"}));
  ASSERT_TRUE(server.ok()) << server.output();
  Session s(server.endpoints());
  zmq::socket_t events = s.subscribe_events();
  const Advance a = measure(s, 1500ms, 2000ms);
  EXPECT_GT(a.sim_per_wall, 0.85);
  EXPECT_LT(a.sim_per_wall, 1.1);
  EXPECT_GT(a.reported, 0.8);
  EXPECT_LT(a.reported, 1.2);
  // Keeping up, it never warns that it cannot.
  Bytes bytes;
  while (const wire::Event* e = next_event(events, bytes, wire::EventBody_Warning, 200ms)) {
    EXPECT_NE(e->body_as_Warning()->code(), wire::WarningCode_CannotKeepUp);
  }
}

// tiny with a 1e-5 s step needs 100k steps per second for realtime, far more than one thread
// does: the server runs flat out and reports the ratio it reaches, which matches the measured
// one.
TEST(Pacing, TooSlowForRealtimeReportsTheRatio) {
  ServerProcess server(tiny_args({"--pace", "realtime"}));
  ASSERT_TRUE(server.ok()) << server.output();
  Session s(server.endpoints());
  zmq::socket_t events = s.subscribe_events();
  std::this_thread::sleep_for(300ms);  // the subscription reaches the server (slow joiner)
  const std::vector<ParamValue> small_step = {number_value("time_step", 1e-5)};
  auto r = s.request([&](uint64_t id) { return protocol::encode_set_params(id, small_step); });
  ASSERT_NE(s.must(r), nullptr);
  EXPECT_EQ(r.get()->code(), wire::ErrorCode_OK);
  const Advance a = measure(s, 1500ms, 3000ms);
  EXPECT_GT(a.sim_per_wall, 0.0);
  EXPECT_LT(a.sim_per_wall, 0.5);
  EXPECT_GT(a.reported, 0.0);
  EXPECT_LT(a.reported, 0.5);
  EXPECT_NEAR(a.reported, a.sim_per_wall, 0.5 * a.sim_per_wall);

  // It says so once, as a CannotKeepUp warning and a log line naming the factor it reaches
  // and what to change, after three whole seconds behind the wall clock.
  Bytes bytes;
  const auto cannot_keep_up = [](const Bytes& b) -> const wire::Event* {
    const wire::Event* e = protocol::verify_event(b);
    return e && e->body_type() == wire::EventBody_Warning &&
                   e->body_as_Warning()->code() == wire::WarningCode_CannotKeepUp
               ? e
               : nullptr;
  };
  const wire::Event* warning = next_accepted(events, bytes, 6000ms, cannot_keep_up);
  ASSERT_NE(warning, nullptr) << "no CannotKeepUp warning; server output:\n" << server.output();
  const std::string message = warning->body_as_Warning()->message()->str();
  EXPECT_NE(message.find("x realtime"), std::string::npos) << message;
  EXPECT_NE(message.find("time_step"), std::string::npos) << message;
  EXPECT_NE(message.find("particle_spacing"), std::string::npos) << message;
  Bytes again;
  EXPECT_EQ(next_accepted(events, again, 2500ms, cannot_keep_up), nullptr)
      << "CannotKeepUp said twice for one stretch behind the wall clock";
  EXPECT_TRUE(server.wait_for_output("cannot keep up with --pace realtime", 2000ms))
      << server.output();
}

}  // namespace
}  // namespace sph::test
