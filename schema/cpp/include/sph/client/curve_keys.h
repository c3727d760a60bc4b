// CURVE key pairs on disk, in ZeroMQ's zcert text format (what czmq's zcert_save and pyzmq's
// zmq.auth.create_certificates write): NAME.key holds the public key, NAME.key_secret both keys.
// Keys are Z85 text, 40 characters for 32 bytes. A secret file that group or others may read
// (or write) is refused: the error names the file, like ssh does with a loose private key.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <zmq.hpp>

namespace sph::client {

inline constexpr size_t kZ85KeyChars = 40;

struct KeyPair {
  std::string public_key;  // Z85
  std::string secret_key;  // Z85; empty when read from a public certificate
};

enum class KeyErrorKind {
  kUnreadable,        // missing, not a regular file, or no permission to read it
  kLoosePermissions,  // a secret file open to group/others, or an allow-list others may write
  kMalformed,         // not a certificate, or a key that is not 40 Z85 characters
  kMismatch,          // the secret file's public key is not the one its secret key makes
  kExists,            // keygen would overwrite a file
  kWriteFailed,
  kNoKeys,  // an allow-list directory without a single certificate
};

// One line for the user; message names the file.
struct KeyError {
  KeyErrorKind kind = KeyErrorKind::kUnreadable;
  std::string path;
  std::string message;
};

template <class T>
struct KeyResult {
  std::optional<T> value;
  KeyError error;
  KeyResult(T v) : value(std::move(v)) {}  // NOLINT: implicit, like Result<T>
  KeyResult(KeyError e) : error(std::move(e)) {}
  explicit operator bool() const { return value.has_value(); }
};

// The public key of any certificate file (a secret file holds it too).
KeyResult<KeyPair> read_public_certificate(const std::string& path);
// Both keys; refused when the file's mode gives group or others any access.
KeyResult<KeyPair> read_secret_certificate(const std::string& path);

struct AllowedKey {
  std::string public_key;  // Z85
  std::string path;        // the certificate it came from
};
// Every certificate in dir (hidden files and *_secret files are skipped); an unreadable or
// malformed one is an error, not a silent omission, and so are a directory or a file that
// others may write (anyone could add a key).
KeyResult<std::vector<AllowedKey>> read_allow_list(const std::string& dir);

// A fresh pair from libsodium (zmq_curve_keypair).
KeyPair generate_key_pair();
// Writes base + ".key" (mode 0644) and base + ".key_secret" (mode 0600); refuses to overwrite.
std::optional<KeyError> write_certificates(const std::string& base, const KeyPair& pair);

// What a client needs: the server's public key and its own pair.
struct ClientKeys {
  std::string server_public_key;
  KeyPair client;
};
// --server-key FILE (the server's NAME.key) and --client-key FILE (the client's NAME.key_secret).
KeyResult<ClientKeys> load_client_keys(const std::string& server_key_file,
                                       const std::string& client_key_file);
// Before connect: makes s a CURVE client of that server.
void apply_client_keys(zmq::socket_t& s, const ClientKeys& keys);
// Before bind: makes s a CURVE server whose clients the ZAP handler of domain checks.
void apply_server_keys(zmq::socket_t& s, const KeyPair& server, const std::string& zap_domain);

}  // namespace sph::client
