// CURVE (issue 16 section 3, docs/security.md) through the real binaries: sph-keygen writes the
// keys, sph-server serves all three channels with CURVE and a ZAP allow-list, and only a
// client holding a listed key and the right server key gets frames, events and replies.
// Every socket here talks to 127.0.0.1 only.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "sph/client/curve_keys.h"
#include "test_session.h"

namespace sph::test {
namespace {

namespace fs = std::filesystem;

// How long a refused client waits before we conclude it gets nothing: several CURVE handshake
// attempts at ZeroMQ's default 100 ms reconnect interval.
constexpr auto kRefusedWait = 1500ms;

// Rewrites a tcp://HOST:PORT endpoint to tcp://127.0.0.1:PORT.
std::string on_loopback(const std::string& endpoint) {
  return "tcp://127.0.0.1" + endpoint.substr(endpoint.rfind(':'));
}

size_t lines_in(const std::string& s) {
  return static_cast<size_t>(std::count(s.begin(), s.end(), '\n'));
}

// Key pairs made by sph-keygen in a fresh directory: server, alice (on the allow-list) and
// mallory (not on it); clients/ holds alice.key only.
class CurveKeys {
 public:
  CurveKeys() {
    char tmpl[] = "/tmp/sph-curve-test-XXXXXX";
    dir_ = mkdtemp(tmpl);
    fs::create_directory(dir_ / "clients");
    for (const char* name : {"server", "alice", "mallory"}) {
      std::string out;
      const auto rc = run_program({SPH_KEYGEN_EXE, (dir_ / name).string()}, 10000ms, &out);
      EXPECT_EQ(rc, 0) << out;
    }
    fs::copy_file(dir_ / "alice.key", dir_ / "clients" / "alice.key");
  }
  ~CurveKeys() {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::vector<std::string> server_args() const {
    return {"--curve-secret", path("server.key_secret"), "--curve-clients", path("clients")};
  }
  // A client of the server that holds `who`'s pair, trusting `server`'s public key.
  client::ClientKeys client(const std::string& who, const std::string& server = "server") const {
    auto keys = client::load_client_keys(path(server + ".key"), path(who + ".key_secret"));
    EXPECT_TRUE(keys) << keys.error.message;
    return keys ? *keys.value : client::ClientKeys{};
  }

 private:
  fs::path dir_;
};

class Curve : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    keys_ = new CurveKeys();
    server_ = new ServerProcess(tiny_args(keys_->server_args()));
  }
  static void TearDownTestSuite() {
    delete server_;
    delete keys_;
  }
  void SetUp() override { ASSERT_TRUE(server_->ok()) << server_->output(); }

  // What a client with these keys (none: nullptr) gets back: a reply to Hello, a frame.
  struct Outcome {
    bool replied = false;
    bool got_frame = false;
  };
  static Outcome try_client(const client::ClientKeys* keys, std::chrono::milliseconds wait) {
    zmq::context_t ctx(1);
    std::optional<client::ClientKeys> curve;
    if (keys) curve = *keys;
    client::ControlClient control(ctx, server_->endpoints().control, wait, curve);
    zmq::socket_t frames =
        client::make_subscriber(ctx, server_->endpoints().frames, false, 1000, keys);
    Outcome o;
    const client::Reply r = control.request(protocol::encode_hello(control.next_id(), "curve"));
    o.replied = r.status != client::Reply::Status::kTimeout;
    Bytes buf;
    o.got_frame = next_frame(frames, buf, wait) != nullptr;
    return o;
  }

  static CurveKeys* keys_;
  static ServerProcess* server_;
};
CurveKeys* Curve::keys_ = nullptr;
ServerProcess* Curve::server_ = nullptr;

TEST_F(Curve, ListedClientGetsRepliesFramesAndEvents) {
  const client::ClientKeys alice = keys_->client("alice");
  const Outcome o = try_client(&alice, 5000ms);
  EXPECT_TRUE(o.replied);
  EXPECT_TRUE(o.got_frame);

  // Events: a parameter change announced on the events channel, with a verified OK reply.
  zmq::context_t ctx(1);
  client::ControlClient control(ctx, server_->endpoints().control, 5000ms, alice);
  zmq::socket_t events =
      client::make_subscriber(ctx, server_->endpoints().events, false, 1000, &alice);
  bool announced = false;
  // Slow joiner: the subscription may not be in place for the first change; try a few.
  for (int attempt = 0; attempt < 10 && !announced; ++attempt) {
    const std::vector<ParamValue> change{number_value("viscosity", 0.01 + 0.001 * attempt)};
    client::Reply r = control.request(protocol::encode_set_params(control.next_id(), change));
    ASSERT_TRUE(r.ok()) << "SetParams over CURVE";
    Bytes buf;
    announced = next_event(events, buf, wire::EventBody_ParamsChanged, 500ms) != nullptr;
  }
  EXPECT_TRUE(announced);
}

TEST_F(Curve, ClientWithoutKeysGetsNothing) {
  const Outcome o = try_client(nullptr, kRefusedWait);
  EXPECT_FALSE(o.replied);
  EXPECT_FALSE(o.got_frame);
}

TEST_F(Curve, ClientWithWrongServerKeyGetsNothing) {
  // Alice's own, listed pair, but she trusts mallory's key as the server's.
  const client::ClientKeys fooled = keys_->client("alice", "mallory");
  const Outcome o = try_client(&fooled, kRefusedWait);
  EXPECT_FALSE(o.replied);
  EXPECT_FALSE(o.got_frame);
}

TEST_F(Curve, ClientNotOnAllowListGetsNothingAndIsLogged) {
  const client::ClientKeys mallory = keys_->client("mallory");
  const Outcome o = try_client(&mallory, kRefusedWait);
  EXPECT_FALSE(o.replied);
  EXPECT_FALSE(o.got_frame);
  auto pub = client::read_public_certificate(keys_->path("mallory.key"));
  ASSERT_TRUE(pub);
  EXPECT_TRUE(server_->wait_for_output("refused client " + pub.value->public_key, 5000ms))
      << server_->output();
}

TEST_F(Curve, SphctlWithKeysWorksAndWithoutTimesOut) {
  const std::vector<std::string> base{SPH_CTL_EXE,
                                      "--control",
                                      server_->endpoints().control,
                                      "--frames",
                                      server_->endpoints().frames,
                                      "--events",
                                      server_->endpoints().events,
                                      "--timeout",
                                      "1500"};
  std::vector<std::string> with_keys = base;
  for (const std::string& a : {std::string("--server-key"), keys_->path("server.key"),
                               std::string("--client-key"), keys_->path("alice.key_secret")}) {
    with_keys.push_back(a);
  }
  std::string out;
  auto status = with_keys;
  status.push_back("status");
  EXPECT_EQ(run_program(status, 10000ms, &out), 0) << out;
  auto watch = with_keys;
  for (const char* a : {"watch", "--count", "2", "--idle", "5000"}) watch.push_back(a);
  EXPECT_EQ(run_program(watch, 15000ms, &out), 0) << out;

  auto plain = base;
  plain.push_back("status");
  EXPECT_EQ(run_program(plain, 10000ms, &out), 3) << "no keys: no reply, exit 3: " << out;
}

TEST(CurveCli, KeygenWritesZcertFilesAndNeverOverwrites) {
  CurveKeys keys;
  struct stat st {};
  ASSERT_EQ(stat(keys.path("server.key_secret").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  ASSERT_EQ(stat(keys.path("server.key").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);
  std::ifstream in(keys.path("server.key_secret"));
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(text.find("ZeroMQ CURVE **Secret** Certificate"), std::string::npos) << text;
  EXPECT_NE(text.find("    secret-key = \""), std::string::npos) << text;
  EXPECT_TRUE(client::read_secret_certificate(keys.path("server.key_secret")));

  std::string out;
  EXPECT_EQ(run_program({SPH_KEYGEN_EXE, keys.path("server")}, 10000ms, &out), 2) << out;
  EXPECT_NE(out.find("exists; not overwritten"), std::string::npos) << out;
  EXPECT_EQ(lines_in(out), 1u) << out;
}

TEST(CurveCli, NonLoopbackBindRefusedWithoutCurve) {
  // Refused before anything is bound, so these addresses never open a socket.
  for (const char* endpoint : {"tcp://0.0.0.0:*", "tcp://*:*", "tcp://localhost:*"}) {
    std::string out;
    const auto rc =
        run_program({SPH_SERVER_EXE, "--scene", "tiny", "--frames", endpoint}, 10000ms, &out);
    EXPECT_EQ(rc, 2) << endpoint << ": " << out;
    EXPECT_EQ(
        out.rfind(std::string("sph-server: error: '") + endpoint + "' is not a loopback address",
                  0),
        0u)
        << out;
    EXPECT_NE(out.find("--insecure"), std::string::npos) << out;
    EXPECT_EQ(lines_in(out), 1u) << out;
  }
  // The whole of 127.0.0.0/8 is loopback: a batch run binds 127.0.0.2 (no traffic) and exits 0.
  std::string out;
  EXPECT_EQ(run_program({SPH_SERVER_EXE, "--scene", "tiny", "--threads", "1", "--steps", "2",
                         "--log-level", "warn", "--frames", "tcp://127.0.0.2:*", "--events",
                         "tcp://127.0.0.1:*", "--control", "tcp://127.0.0.1:*"},
                        30000ms, &out),
            0)
      << out;
  // The CURVE options go together, and --insecure does not go with them.
  CurveKeys keys;
  EXPECT_EQ(run_program({SPH_SERVER_EXE, "--curve-secret", keys.path("server.key_secret")}, 10000ms,
                        &out),
            2)
      << out;
  EXPECT_NE(out.find("--curve-clients"), std::string::npos) << out;
  EXPECT_EQ(run_program({SPH_SERVER_EXE, "--insecure", "--curve-secret",
                         keys.path("server.key_secret"), "--curve-clients", keys.path("clients")},
                        10000ms, &out),
            2)
      << out;
}

TEST(CurveCli, InsecureServesNonLoopbackWithAWarning) {
  // Bound on 0.0.0.0 but only ever reached through 127.0.0.1.
  ServerProcess server(tiny_args({"--insecure", "--frames", "tcp://0.0.0.0:*"}));
  ASSERT_TRUE(server.ok()) << server.output();
  EXPECT_NE(server.output().find("--insecure: tcp://0.0.0.0:"), std::string::npos)
      << server.output();
  zmq::context_t ctx(1);
  zmq::socket_t frames = client::make_subscriber(ctx, on_loopback(server.endpoints().frames));
  Bytes buf;
  EXPECT_NE(next_frame(frames, buf), nullptr);
}

TEST(CurveCli, LooseOrBadKeyFilesAreRefusedByName) {
  CurveKeys keys;
  const std::string secret = keys.path("server.key_secret");
  ASSERT_EQ(chmod(secret.c_str(), 0640), 0);
  auto loaded = client::read_secret_certificate(secret);
  ASSERT_FALSE(loaded);
  EXPECT_EQ(loaded.error.kind, client::KeyErrorKind::kLoosePermissions);
  EXPECT_EQ(loaded.error.path, secret);

  // The server: one line naming the file, exit 2.
  std::string out;
  auto args = tiny_args(keys.server_args());
  args.insert(args.begin(), SPH_SERVER_EXE);
  EXPECT_EQ(run_program(args, 10000ms, &out), 2) << out;
  EXPECT_NE(out.find("'" + secret + "': secret key file is open to group or others (mode 0640)"),
            std::string::npos)
      << out;
  EXPECT_EQ(lines_in(out), 1u) << out;

  // sphctl, before it sends anything.
  const std::string alice = keys.path("alice.key_secret");
  ASSERT_EQ(chmod(alice.c_str(), 0604), 0);
  EXPECT_EQ(run_program({SPH_CTL_EXE, "--server-key", keys.path("server.key"), "--client-key",
                         alice, "status"},
                        10000ms, &out),
            2)
      << out;
  EXPECT_EQ(out.rfind("sphctl: error: --client-key '" + alice + "': secret key file is open", 0),
            0u)
      << out;
  EXPECT_EQ(lines_in(out), 1u) << out;

  // An allow-list entry that is not a certificate is an error, not a silent omission.
  ASSERT_EQ(chmod(secret.c_str(), 0600), 0);
  std::ofstream(keys.path("clients/notes.txt")) << "not a key\n";
  EXPECT_EQ(run_program(args, 10000ms, &out), 2) << out;
  EXPECT_NE(out.find("notes.txt': no public-key"), std::string::npos) << out;
}

}  // namespace
}  // namespace sph::test
