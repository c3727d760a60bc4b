#include "sph/client/curve_keys.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>

namespace sph::client {
namespace {

KeyError make_error(KeyErrorKind kind, const std::string& path, const std::string& what) {
  return {kind, path, "'" + path + "': " + what};
}

std::string mode_text(mode_t mode) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04o", static_cast<unsigned>(mode & 07777));
  return buf;
}

bool is_z85_key(const std::string& k) {
  uint8_t bytes[32];
  return k.size() == kZ85KeyChars && zmq_z85_decode(bytes, k.c_str()) != nullptr;
}

// The quoted value of `name = "..."` on one line of a zcert file, if the line is that.
// Z85 contains '=' but never '"'.
std::optional<std::string> field(const std::string& line, const std::string& name) {
  const size_t start = line.find_first_not_of(" \t");
  if (start == std::string::npos || line.compare(start, name.size(), name) != 0) return {};
  size_t p = line.find_first_not_of(" \t", start + name.size());
  if (p == std::string::npos || line[p] != '=') return {};
  p = line.find_first_not_of(" \t", p + 1);
  if (p == std::string::npos) return std::string();
  if (line[p] != '"') return line.substr(p, line.find_last_not_of(" \t\r") - p + 1);
  const size_t end = line.find('"', p + 1);
  return end == std::string::npos ? line.substr(p + 1) : line.substr(p + 1, end - p - 1);
}

KeyResult<KeyPair> parse_certificate(const std::string& path, bool need_secret) {
  std::ifstream in(path);
  if (!in) return make_error(KeyErrorKind::kUnreadable, path, std::strerror(errno));
  KeyPair pair;
  std::string line;
  for (int n = 0; std::getline(in, line) && n < 1000; ++n) {
    if (auto v = field(line, "public-key")) pair.public_key = *v;
    if (auto v = field(line, "secret-key")) pair.secret_key = *v;
  }
  if (!is_z85_key(pair.public_key)) {
    return make_error(KeyErrorKind::kMalformed, path,
                      "no public-key of 40 Z85 characters (not a ZeroMQ certificate?)");
  }
  if (!need_secret) {
    pair.secret_key.clear();
    return pair;
  }
  if (!is_z85_key(pair.secret_key)) {
    return make_error(KeyErrorKind::kMalformed, path,
                      "no secret-key of 40 Z85 characters (is this the .key_secret file?)");
  }
  char derived[kZ85KeyChars + 1];
  if (zmq_curve_public(derived, pair.secret_key.c_str()) != 0 || pair.public_key != derived) {
    return make_error(KeyErrorKind::kMismatch, path,
                      "its public-key does not belong to its secret-key");
  }
  return pair;
}

}  // namespace

KeyResult<KeyPair> read_public_certificate(const std::string& path) {
  return parse_certificate(path, false);
}

KeyResult<KeyPair> read_secret_certificate(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) {
    return make_error(KeyErrorKind::kUnreadable, path, std::strerror(errno));
  }
  if (!S_ISREG(st.st_mode)) return make_error(KeyErrorKind::kUnreadable, path, "not a file");
  if (st.st_mode & (S_IRWXG | S_IRWXO)) {
    return make_error(KeyErrorKind::kLoosePermissions, path,
                      "secret key file is open to group or others (mode " + mode_text(st.st_mode) +
                          "); chmod 600 it");
  }
  return parse_certificate(path, true);
}

KeyResult<std::vector<AllowedKey>> read_allow_list(const std::string& dir) {
  struct stat st {};
  if (stat(dir.c_str(), &st) != 0) {
    return make_error(KeyErrorKind::kUnreadable, dir, std::strerror(errno));
  }
  if (!S_ISDIR(st.st_mode)) return make_error(KeyErrorKind::kUnreadable, dir, "not a directory");
  if (st.st_mode & S_IWOTH) {
    return make_error(KeyErrorKind::kLoosePermissions, dir,
                      "others may add keys to it (mode " + mode_text(st.st_mode) + ")");
  }
  DIR* d = opendir(dir.c_str());
  if (!d) return make_error(KeyErrorKind::kUnreadable, dir, std::strerror(errno));
  std::vector<std::string> names;
  while (const dirent* e = readdir(d)) {
    const std::string name = e->d_name;
    const bool secret = name.size() >= 7 && name.compare(name.size() - 7, 7, "_secret") == 0;
    if (name.empty() || name[0] == '.' || secret) continue;
    names.push_back(name);
  }
  closedir(d);
  // Sorted, so that errors and the log come out the same every run.
  std::sort(names.begin(), names.end());
  std::vector<AllowedKey> keys;
  for (const std::string& name : names) {
    const std::string path = dir + "/" + name;
    if (stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;
    if (st.st_mode & S_IWOTH) {
      return make_error(KeyErrorKind::kLoosePermissions, path,
                        "others may write this allowed key (mode " + mode_text(st.st_mode) + ")");
    }
    auto cert = read_public_certificate(path);
    if (!cert) return cert.error;
    keys.push_back({cert.value->public_key, path});
  }
  if (keys.empty()) {
    return make_error(KeyErrorKind::kNoKeys, dir, "no client certificates (NAME.key) in it");
  }
  return keys;
}

KeyPair generate_key_pair() {
  char pub[kZ85KeyChars + 1];
  char sec[kZ85KeyChars + 1];
  // Fails only without CURVE support, which our libzmq (libsodium) has.
  if (zmq_curve_keypair(pub, sec) != 0) throw zmq::error_t();
  return {pub, sec};
}

namespace {

std::string header(const char* kind) {
  char when[32];
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S", &tm);
  return std::string("#   ****  Generated on ") + when + " by sph-keygen  ****\n" +
         "#   ZeroMQ CURVE " + kind + " Certificate\n";
}

std::optional<KeyError> write_new_file(const std::string& path, const std::string& text,
                                       mode_t mode) {
  const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
  if (fd < 0) {
    return make_error(errno == EEXIST ? KeyErrorKind::kExists : KeyErrorKind::kWriteFailed, path,
                      errno == EEXIST ? "exists; not overwritten" : std::strerror(errno));
  }
  // The umask may only have narrowed the mode; make it exact.
  bool ok = fchmod(fd, mode) == 0;
  ok = ok && write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  ok = close(fd) == 0 && ok;
  if (!ok) return make_error(KeyErrorKind::kWriteFailed, path, std::strerror(errno));
  return std::nullopt;
}

}  // namespace

std::optional<KeyError> write_certificates(const std::string& base, const KeyPair& pair) {
  const std::string pub_path = base + ".key";
  const std::string sec_path = base + ".key_secret";
  for (const std::string& p : {pub_path, sec_path}) {
    if (access(p.c_str(), F_OK) == 0) {
      return make_error(KeyErrorKind::kExists, p, "exists; not overwritten");
    }
  }
  const std::string pub_text = header("Public") +
                               "#   Give this file to the other side; it holds no secret.\n\n"
                               "metadata\ncurve\n    public-key = \"" +
                               pair.public_key + "\"\n";
  const std::string sec_text = header("**Secret**") +
                               "#   DO NOT PROVIDE THIS FILE TO OTHER USERS nor change its "
                               "permissions.\n\nmetadata\ncurve\n    public-key = \"" +
                               pair.public_key + "\"\n    secret-key = \"" + pair.secret_key +
                               "\"\n";
  if (auto e = write_new_file(sec_path, sec_text, 0600)) return e;
  if (auto e = write_new_file(pub_path, pub_text, 0644)) {
    unlink(sec_path.c_str());
    return e;
  }
  return std::nullopt;
}

KeyResult<ClientKeys> load_client_keys(const std::string& server_key_file,
                                       const std::string& client_key_file) {
  auto server = read_public_certificate(server_key_file);
  if (!server) return server.error;
  auto client = read_secret_certificate(client_key_file);
  if (!client) return client.error;
  return ClientKeys{server.value->public_key, *client.value};
}

void apply_client_keys(zmq::socket_t& s, const ClientKeys& keys) {
  s.set(zmq::sockopt::curve_serverkey, keys.server_public_key);
  s.set(zmq::sockopt::curve_publickey, keys.client.public_key);
  s.set(zmq::sockopt::curve_secretkey, keys.client.secret_key);
}

void apply_server_keys(zmq::socket_t& s, const KeyPair& server, const std::string& zap_domain) {
  s.set(zmq::sockopt::curve_server, 1);
  s.set(zmq::sockopt::curve_secretkey, server.secret_key);
  s.set(zmq::sockopt::zap_domain, zap_domain);
}

}  // namespace sph::client
