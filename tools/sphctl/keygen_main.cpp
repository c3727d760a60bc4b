// sph-keygen: writes a CURVE key pair as ZeroMQ certificate files, PATH.key (public, give it to
// the other side) and PATH.key_secret (mode 0600, keep it). Never overwrites a file.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "sph/client/curve_keys.h"
#include "sph/runtime/cli_exit.h"

int main(int argc, char** argv) {
  CLI::App app{
      "sph-keygen: writes a CURVE key pair for sph-server and its clients (docs/security.md).\n"
      "PATH.key holds the public key, PATH.key_secret both keys (mode 0600).\n"
      "Exit codes: 0 written, 2 usage error or a file that exists or cannot be written."};
  std::vector<std::string> bases;
  app.add_option("PATH", bases, "Where to write, without the extension (e.g. keys/server)")
      ->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return sph::runtime::exit_for_parse_error(app, e, "sph-keygen");
  }
  if (!zmq_has("curve")) {
    std::fprintf(stderr, "sph-keygen: error: this libzmq was built without CURVE\n");
    return sph::runtime::kExitUsage;
  }
  for (const std::string& base : bases) {
    const sph::client::KeyPair pair = sph::client::generate_key_pair();
    if (auto error = sph::client::write_certificates(base, pair)) {
      std::fprintf(stderr, "sph-keygen: error: %s\n", error->message.c_str());
      return sph::runtime::kExitUsage;
    }
    std::printf("%s.key %s.key_secret public-key=%s\n", base.c_str(), base.c_str(),
                pair.public_key.c_str());
  }
  return 0;
}
