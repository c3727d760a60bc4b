#include "cli.h"

#include <CLI/CLI.hpp>
#include <map>

namespace sph::server {

std::variant<ServerOptions, int> parse_command_line(int argc, char** argv) {
  ServerOptions o;
  CLI::App app{
      "sph-server: runs an SPH scene headless and serves it over ZeroMQ.\n"
      "Frames (PUB), events (PUB) and control (ROUTER) each have their own endpoint; the\n"
      "defaults listen on the loopback only. A port of '*' picks a free one (the endpoints\n"
      "bound are printed on stdout)."};
  app.add_option("--scene", o.scene, "Scene name from the scene folder, or a path to a .json")
      ->capture_default_str();
  app.add_option("--frames", o.frames_endpoint, "Frames PUB endpoint")->capture_default_str();
  app.add_option("--events", o.events_endpoint, "Events PUB endpoint")->capture_default_str();
  app.add_option("--control", o.control_endpoint, "Control ROUTER endpoint")->capture_default_str();
  app.add_option("--publish-hz", o.publish_hz, "Frames published per second")
      ->check(CLI::Range(0.1, 1000.0))
      ->capture_default_str();
  app.add_option("--threads", o.threads, "Solver threads (0: OpenMP's default)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  app.add_flag("--paused", o.start_paused, "Start paused (Resume or Step to advance)");
  app.add_option("--steps", o.batch_steps,
                 "Batch mode: run N steps flat out (unless --pace is given), then exit 0")
      ->check(CLI::PositiveNumber);
  const std::map<std::string, Pace> paces{{"realtime", Pace::kRealtime}, {"max", Pace::kMax}};
  auto* pace =
      app.add_option("--pace", o.pace,
                     "realtime: simulated time follows the wall clock; max: flat out")
          ->transform(
              CLI::CheckedTransformer(paces, CLI::ignore_case).description("{realtime,max}"))
          ->default_str("realtime");
  app.add_flag("--quantize", o.quantize,
               "Send positions and colours as 16-bit integers (half the frame size)");
  const std::map<std::string, LogLevel> levels{{"error", LogLevel::kError},
                                               {"warn", LogLevel::kWarn},
                                               {"info", LogLevel::kInfo},
                                               {"debug", LogLevel::kDebug}};
  app.add_option("--log-level", o.log_level, "error, warn, info or debug")
      ->transform(
          CLI::CheckedTransformer(levels, CLI::ignore_case).description("{error,warn,info,debug}"))
      ->default_str("info");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (o.batch_steps > 0 && pace->count() == 0) o.pace = Pace::kMax;
  return o;
}

}  // namespace sph::server
