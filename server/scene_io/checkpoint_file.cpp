#include "sph/checkpoint_file.h"

#include "sph/crc32.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace sph {
namespace {

using nlohmann::json;

constexpr char kMagic[8] = {'S', 'P', 'H', 'C', 'K', 'P', 'T', '\0'};
constexpr uint32_t tag(const char (&t)[5]) {
  return static_cast<uint32_t>(t[0]) | static_cast<uint32_t>(t[1]) << 8 |
         static_cast<uint32_t>(t[2]) << 16 | static_cast<uint32_t>(t[3]) << 24;
}
constexpr uint32_t kMeta = tag("META"), kParticles = tag("PART"), kSolver = tag("SOLV");

// Append-only byte buffer (the machines we build for are little-endian, as the format is).
struct Writer {
  std::string bytes;
  template <class T>
  void put(const T& v) {
    bytes.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  template <class T>
  void put_array(const std::vector<T>& v) {
    if (!v.empty()) bytes.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void section(uint32_t t, const std::string& payload) {
    put(t);
    put(static_cast<uint64_t>(payload.size()));
    bytes += payload;
    put(crc32(reinterpret_cast<const uint8_t*>(payload.data()), payload.size()));
  }
};

struct Reader {
  const std::string& bytes;
  size_t at = 0;
  bool take(void* out, size_t n) {
    if (n == 0) return true;  // an empty array's data() may be null: no memcpy at all
    if (bytes.size() - at < n) return false;
    std::memcpy(out, bytes.data() + at, n);
    at += n;
    return true;
  }
  template <class T>
  bool get(T& v) {
    return take(&v, sizeof v);
  }
  template <class T>
  bool get_array(std::vector<T>& v, uint64_t count) {
    if (count > (bytes.size() - at) / sizeof(T)) return false;
    v.resize(count);
    return take(v.data(), count * sizeof(T));
  }
};

json param_json(const ParamValue& v) {
  if (const double* d = std::get_if<double>(&v)) return *d;
  if (const Vec3* g = std::get_if<Vec3>(&v)) return json::array({g->x, g->y, g->z});
  return std::get<std::string>(v);
}

std::string particles_payload(const ParticleState& p) {
  Writer w;
  for (const auto* a :
       {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.ax, &p.ay, &p.az, &p.density, &p.pressure}) {
    w.put_array(*a);
  }
  w.put_array(p.id);
  return w.bytes;
}

std::string solver_payload(const SolverState& s) {
  Writer w;
  w.put(static_cast<uint32_t>(s.arrays.size()));
  for (const auto& a : s.arrays) {
    w.put(static_cast<uint64_t>(a.size()));
    w.put_array(a);
  }
  w.put(static_cast<uint32_t>(s.scalars.size()));
  w.put_array(s.scalars);
  return w.bytes;
}

// The emitters' state of META (version 2), or for version 1 what a fresh scene has: the
// scene's switches, no progress, ids continuing after the largest.
Status read_emission(const json& meta, uint32_t version, Checkpoint& c) {
  EmissionState& em = c.emission;
  const auto bad = [] {
    return Error{ErrorCode::kFileError, "its emission state is not what this program writes",
                 "emission"};
  };
  if (version < 2) {
    for (const Emitter& e : c.scene.emitters) em.emitters.push_back({e.enabled, 0.0});
    uint32_t next = 0;
    for (uint32_t id : c.particles.id) next = std::max(next, id + 1);
    em.next_id = next;
    return Ok{};
  }
  const json e = meta.value("emission", json());
  if (!e.is_object() || !e.value("next_id", json()).is_number_unsigned() ||
      !e.value("emitted", json()).is_number_unsigned() ||
      !e.value("removed", json()).is_number_unsigned() || !e.value("emitters", json()).is_array()) {
    return bad();
  }
  em.next_id = e["next_id"].get<uint32_t>();
  em.emitted_total = e["emitted"].get<uint64_t>();
  em.removed_total = e["removed"].get<uint64_t>();
  for (const json& s : e["emitters"]) {
    if (!s.is_object() || !s.value("enabled", json()).is_boolean() ||
        !s.value("progress", json()).is_number()) {
      return bad();
    }
    em.emitters.push_back({s["enabled"].get<bool>(), s["progress"].get<double>()});
  }
  return Ok{};
}

Error file_error(const std::filesystem::path& path, const std::string& why) {
  return Error{ErrorCode::kFileError, "checkpoint '" + path.string() + "': " + why, "checkpoint"};
}

}  // namespace

Status write_checkpoint(const std::filesystem::path& path, const Checkpoint& c) {
  json params = json::object();
  for (const ParamDecl& d : param_decls()) {
    if (d.mutability != ParamMutability::kReadOnly)
      params[d.name] = param_json(get_param(c.params, d));
  }
  json driven = json::array();
  for (const Pose& p : c.driven) {
    driven.push_back(
        {p.offset.x, p.offset.y, p.offset.z, p.velocity.x, p.velocity.y, p.velocity.z});
  }
  json emitters = json::array();
  for (const EmitterState& e : c.emission.emitters) {
    emitters.push_back({{"enabled", e.enabled}, {"progress", e.progress}});
  }
  const json meta = {{"time", c.time},
                     {"steps", c.steps},
                     {"particles", c.particles.size()},
                     {"params", std::move(params)},
                     {"scene", scene_to_json(c.scene)},
                     {"driven", std::move(driven)},
                     {"emission",
                      {{"next_id", c.emission.next_id},
                       {"emitted", c.emission.emitted_total},
                       {"removed", c.emission.removed_total},
                       {"emitters", std::move(emitters)}}}};
  Writer w;
  w.bytes.append(kMagic, sizeof kMagic);
  w.put(kCheckpointVersion);
  w.section(kMeta, meta.dump());
  w.section(kParticles, particles_payload(c.particles));
  w.section(kSolver, solver_payload(c.solver));

  std::filesystem::path tmp = path;
  tmp += ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return file_error(path, std::string("cannot create: ") + std::strerror(errno));
  size_t done = 0;
  while (done < w.bytes.size()) {
    const ssize_t n = ::write(fd, w.bytes.data() + done, w.bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = std::strerror(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      return file_error(path, "cannot write: " + why);
    }
    done += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    ::unlink(tmp.c_str());
    return file_error(path, std::string("cannot flush: ") + std::strerror(errno));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    ::unlink(tmp.c_str());
    return file_error(path, std::string("cannot rename into place: ") + std::strerror(errno));
  }
  // The rename itself reaches the disk with the directory.
  std::filesystem::path dir = path.parent_path();
  if (dir.empty()) dir = ".";
  if (const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
  return Ok{};
}

Result<Checkpoint> read_checkpoint(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return file_error(path, "cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  const std::string bytes = text.str();
  Reader r{bytes};
  char magic[8];
  uint32_t version = 0;
  if (!r.take(magic, sizeof magic) || std::memcmp(magic, kMagic, sizeof kMagic) != 0) {
    return file_error(path, "not an sph checkpoint (no SPHCKPT magic)");
  }
  if (!r.get(version)) return file_error(path, "truncated in its header");
  if (version > kCheckpointVersion) {
    return file_error(path, "format version " + std::to_string(version) +
                                " is newer than this program's " +
                                std::to_string(kCheckpointVersion));
  }
  std::string payloads[3];
  const uint32_t tags[3] = {kMeta, kParticles, kSolver};
  for (int s = 0; s < 3; ++s) {
    uint32_t t = 0, crc = 0;
    uint64_t length = 0;
    if (!r.get(t) || !r.get(length) || length > bytes.size() - r.at) {
      return file_error(path, "truncated (section " + std::to_string(s + 1) + " of 3)");
    }
    if (t != tags[s])
      return file_error(path, "section " + std::to_string(s + 1) + " is not where expected");
    payloads[s] = bytes.substr(r.at, length);
    r.at += length;
    if (!r.get(crc))
      return file_error(path, "truncated (section " + std::to_string(s + 1) + " of 3)");
    if (crc != crc32(reinterpret_cast<const uint8_t*>(payloads[s].data()), payloads[s].size())) {
      return file_error(path, "damaged: section " + std::to_string(s + 1) + " fails its CRC-32");
    }
  }

  Checkpoint c;
  const json meta = json::parse(payloads[0], nullptr, /*allow_exceptions=*/false);
  if (meta.is_discarded() || !meta.is_object() || !meta.contains("scene") ||
      !meta["scene"].is_string() || !meta.contains("params") || !meta["params"].is_object() ||
      !meta.value("time", json()).is_number() ||
      !meta.value("steps", json()).is_number_unsigned() ||
      !meta.value("particles", json()).is_number_unsigned()) {
    return file_error(path, "its META section is not what this program writes");
  }
  auto scene = parse_scene(meta["scene"].get<std::string>(), path.string() + " (scene)");
  if (!scene) return file_error(path, scene.error().message);
  c.scene = scene.value();
  std::vector<ParamUpdate> updates;
  for (auto it = meta["params"].begin(); it != meta["params"].end(); ++it) {
    const json& v = it.value();
    if (v.is_number()) {
      updates.push_back({it.key(), v.get<double>()});
    } else if (v.is_string()) {
      updates.push_back({it.key(), v.get<std::string>()});
    } else if (v.is_array() && v.size() == 3 && v[0].is_number() && v[1].is_number() &&
               v[2].is_number()) {
      updates.push_back(
          {it.key(), Vec3{v[0].get<double>(), v[1].get<double>(), v[2].get<double>()}});
    } else {
      return file_error(path, "parameter '" + it.key() + "' has a value of no known type");
    }
  }
  auto params = apply_param_updates(Params{}, updates);
  if (!params) return file_error(path, params.error().message);
  c.params = params.value();
  // Version 2: the driven obstacles' poses, six numbers each (absent before).
  if (meta.contains("driven")) {
    const json& d = meta["driven"];
    if (!d.is_array()) return file_error(path, "its driven obstacle poses are not an array");
    for (const json& e : d) {
      if (!e.is_array() || e.size() != 6) {
        return file_error(path, "a driven obstacle pose is not six numbers");
      }
      double v[6];
      for (size_t k = 0; k < 6; ++k) {
        if (!e[k].is_number()) return file_error(path, "a driven obstacle pose is not six numbers");
        v[k] = e[k].get<double>();
      }
      c.driven.push_back({{v[0], v[1], v[2]}, {v[3], v[4], v[5]}});
    }
  }
  c.time = meta["time"].get<double>();
  c.steps = meta["steps"].get<uint64_t>();

  const uint64_t n = meta["particles"].get<uint64_t>();
  Reader pr{payloads[1]};
  ParticleState& p = c.particles;
  for (auto* a :
       {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.ax, &p.ay, &p.az, &p.density, &p.pressure}) {
    if (!pr.get_array(*a, n)) return file_error(path, "its particle arrays are short");
  }
  if (!pr.get_array(p.id, n) || pr.at != payloads[1].size()) {
    return file_error(path, "its particle arrays do not match the particle count");
  }
  Reader sr{payloads[2]};
  uint32_t arrays = 0, scalars = 0;
  if (!sr.get(arrays)) return file_error(path, "its solver section is short");
  // Each array takes at least its 8-byte length: a count beyond that is damage, not a
  // reason to allocate.
  if (arrays > (payloads[2].size() - sr.at) / sizeof(uint64_t)) {
    return file_error(path, "its solver section is malformed");
  }
  c.solver.arrays.resize(arrays);
  for (auto& a : c.solver.arrays) {
    uint64_t len = 0;
    if (!sr.get(len) || !sr.get_array(a, len))
      return file_error(path, "its solver section is short");
  }
  if (!sr.get(scalars) || !sr.get_array(c.solver.scalars, scalars) || sr.at != payloads[2].size()) {
    return file_error(path, "its solver section is malformed");
  }
  if (auto s = read_emission(meta, version, c); !s) return file_error(path, s.error().message);
  return c;
}

}  // namespace sph
