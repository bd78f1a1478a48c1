// Roadmap files (binary, keyed by the setup hash) and the JSON export.
#include "armplan/roadmap/roadmap_io.hpp"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <type_traits>

#include "../util/json_text.hpp"
#include "armplan/error.hpp"

namespace armplan {
namespace {

constexpr char kMagic[8] = {'A', 'R', 'M', 'P', 'L', 'R', 'M', '\0'};

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    const auto* p = reinterpret_cast<const char*>(&v);
    buf_.insert(buf_.end(), p, p + sizeof(T));
  }
  void putDoubles(const double* p, size_t n) {
    const auto* c = reinterpret_cast<const char*>(p);
    buf_.insert(buf_.end(), c, c + n * sizeof(double));
  }
  std::vector<char>& buffer() { return buf_; }

 private:
  std::vector<char> buf_;
};

class Reader {
 public:
  Reader(const std::vector<char>& buf, size_t end, const std::string& path)
      : buf_(buf), end_(end), path_(path) {}
  template <class T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, buf_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  void getDoubles(double* p, size_t n) {
    if (n == 0) return;  // p may be null (an empty matrix)
    need(n * sizeof(double));
    std::memcpy(p, buf_.data() + pos_, n * sizeof(double));
    pos_ += n * sizeof(double);
  }
  void need(size_t bytes) const {
    if (pos_ + bytes > end_) throw Error(path_ + ": roadmap file is truncated");
  }
  [[nodiscard]] size_t pos() const { return pos_; }
  void skip(size_t bytes) {
    need(bytes);
    pos_ += bytes;
  }

 private:
  const std::vector<char>& buf_;
  size_t end_;
  size_t pos_ = 0;
  const std::string& path_;
};

void hashField(SetupHash& h, Shape::Kind k) {
  h.add(static_cast<std::int64_t>(k));
}
void hashField(SetupHash& h, const Eigen::Isometry3d& p) {
  h.add(p.matrix().data(), 16 * sizeof(double));
}
void hashField(SetupHash& h, const Eigen::Vector3d& v) {
  h.add(v.data(), 3 * sizeof(double));
}
void hashField(SetupHash& h, double v) {
  h.add(v);
}
template <class T>
void hashField(SetupHash& h, const std::vector<T>& items) {
  h.add(static_cast<std::int64_t>(items.size()));
  for (const T& x : items) h.add(x.data(), sizeof(x));
}

/// Every field of the shape (forEachShapeField), lists with their sizes.
void hashShape(SetupHash& h, const Shape& s) {
  forEachShapeField(s, [&h](const auto& field) { hashField(h, field); });
}

/// Full precision, with the JSON convention of detail::num.
std::string num(double v) {
  return detail::num(v, 17);
}

}  // namespace

SetupHash& SetupHash::add(const void* data, size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < bytes; ++i) {
    h_ ^= p[i];
    h_ *= 1099511628211ull;
  }
  return *this;
}
SetupHash& SetupHash::add(double v) {
  return add(&v, sizeof v);
}
SetupHash& SetupHash::add(std::int64_t v) {
  return add(&v, sizeof v);
}
SetupHash& SetupHash::add(std::string_view s) {
  add(static_cast<std::int64_t>(s.size()));
  return add(s.data(), s.size());
}

std::uint64_t setupHash(const RobotModel& robot, const World& world, const PrmParams& prm,
                        const EdgeSimulator* sim) {
  SetupHash h;
  h.add(std::string_view("armplan-roadmap"));
  const RobotSpec& r = robot.spec();
  h.add(static_cast<std::int64_t>(r.joints.size()));
  for (const JointSpec& j : r.joints) {
    h.add(static_cast<std::int64_t>(j.type)).add(j.a).add(j.alpha).add(j.d).add(j.offset);
    h.add(j.limits.lower).add(j.limits.upper).add(j.limits.velocity).add(j.limits.acceleration);
    h.add(j.limits.effort.value_or(-1.0)).add(j.mass);
    h.add(static_cast<std::int64_t>(j.com.has_value()));
    if (j.com) h.add(j.com->data(), 3 * sizeof(double));
    h.add(static_cast<std::int64_t>(j.inertia.has_value()));
    if (j.inertia) h.add(j.inertia->data(), 9 * sizeof(double));
    h.add(static_cast<std::int64_t>(j.geometry.kind)).add(j.geometry.radius);
    h.add(j.geometry.box_size.data(), 3 * sizeof(double));
    h.add(j.geometry.box_pose.matrix().data(), 16 * sizeof(double));
    h.add(j.viscous_friction).add(j.coulomb_friction).add(j.armature);
    // Placements and link shapes (absent from DH robots, whose hash they leave unchanged).
    if (j.placement) {
      h.add(std::string_view("placement"));
      h.add(j.placement->origin.matrix().data(), 16 * sizeof(double));
      h.add(j.placement->axis.data(), 3 * sizeof(double));
    }
    if (!j.geometry.shapes.empty()) h.add(static_cast<std::int64_t>(j.geometry.shapes.size()));
    for (const Shape& sh : j.geometry.shapes) hashShape(h, sh);
  }
  h.add(r.base.matrix().data(), 16 * sizeof(double));
  h.add(r.tool.matrix().data(), 16 * sizeof(double));
  h.add(r.payload.mass).add(r.payload.com.data(), 3 * sizeof(double));
  h.add(r.payload.inertia.data(), 9 * sizeof(double));
  h.add(r.gravity.data(), 3 * sizeof(double)).add(r.coulomb_epsilon);
  if (!r.tool_shapes.empty() || !r.payload.shapes.empty()) {  // (absent: hash unchanged)
    h.add(std::string_view("tool_shapes")).add(static_cast<std::int64_t>(r.tool_shapes.size()));
    for (const Shape& sh : r.tool_shapes) hashShape(h, sh);
    h.add(static_cast<std::int64_t>(r.payload.shapes.size()));
    for (const Shape& sh : r.payload.shapes) hashShape(h, sh);
  }
  if (!r.base_shapes.empty()) {  // (absent: hash unchanged)
    h.add(std::string_view("base_shapes")).add(static_cast<std::int64_t>(r.base_shapes.size()));
    for (const Shape& sh : r.base_shapes) hashShape(h, sh);
  }
  if (!r.allowed_collisions.empty()) {  // (absent from robots without, whose hash they keep)
    h.add(std::string_view("allowed_collisions"));
    for (const auto& [a, b] : r.allowed_collisions)
      h.add(static_cast<std::int64_t>(a)).add(static_cast<std::int64_t>(b));
  }
  for (const Obstacle& o : world.obstacles) {
    h.add(std::string_view(o.name));
    hashShape(h, o.shape);
  }
  for (const HazardZone& z : world.hazards) {
    h.add(std::string_view(z.name)).add(z.multiplier).add(static_cast<std::int64_t>(z.forbidden));
    hashShape(h, z.shape);
  }
  h.add(static_cast<std::int64_t>(prm.sampler)).add(static_cast<std::int64_t>(prm.nodes));
  h.add(static_cast<std::int64_t>(prm.k)).add(prm.radius.value_or(-1.0));
  h.add(static_cast<std::int64_t>(prm.seed)).add(prm.resolution).add(prm.tip_cell.value_or(-1.0));
  h.add(static_cast<std::int64_t>(prm.attempts_per_node));
  h.add(static_cast<std::int64_t>(sim != nullptr));
  if (sim) {
    for (const MotorParams& m : sim->motors()) {
      h.add(m.resistance).add(m.inductance).add(m.torque_constant).add(m.back_emf_constant);
      h.add(m.rotor_inertia).add(m.rotor_viscous).add(m.gear_ratio);
      h.add(m.voltage_limit.value_or(-1.0)).add(m.current_limit.value_or(-1.0));
    }
    const ControllerParams& c = sim->controller();
    h.add(static_cast<std::int64_t>(c.law)).add(c.bandwidth).add(c.damping_ratio);
    h.add(c.current_loop_time_constant).add(static_cast<std::int64_t>(c.inductance_feedforward));
    h.add(c.thesis_kp).add(c.min_duration).add(c.position_tolerance).add(c.velocity_tolerance);
    h.add(c.max_settle_time).add(c.divergence_error);
    const SimulationParams& s = sim->simulation();
    h.add(s.dt).add(static_cast<std::int64_t>(sim->electricalModel()));
    h.add(static_cast<std::int64_t>(s.regeneration)).add(s.regeneration_efficiency);
    h.add(static_cast<std::int64_t>(s.evaluation));
    h.add(s.plant.payload_mass).add(s.plant.payload_com.x()).add(s.plant.payload_com.y());
    h.add(s.plant.payload_com.z()).add(s.plant.mass_scale).add(s.plant.friction_scale);
  }
  return h.value();
}

bool isRoadmapFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return false;
  std::ifstream in(path, std::ios::binary);
  char head[sizeof(kMagic)] = {};
  in.read(head, sizeof head);
  return in.gcount() == static_cast<std::streamsize>(sizeof head) &&
         std::memcmp(head, kMagic, sizeof kMagic) == 0;
}

namespace {

// A roadmap array (std::vector or Eigen matrix) as raw entries.
template <class A>
size_t elementSize(const A& a) {
  return sizeof(*a.data());
}
template <class A>
size_t countOf(const A& a) {
  return static_cast<size_t>(a.size());
}
template <class A>
auto bytesOf(A& a) {
  using Byte = std::conditional_t<std::is_const_v<A>, const char, char>;
  return reinterpret_cast<Byte*>(a.data());
}
/// Flags read from a file are 0 or 1.
template <class T>
void normalize(std::vector<T>& a) {
  if constexpr (std::is_same_v<T, std::uint8_t>)
    for (auto& x : a) x = x != 0 ? 1 : 0;
}
template <class M>
void normalize(M&) {}

constexpr size_t kHeaderBytes = sizeof(kMagic) + 4 + 8;  // magic, version, setup hash

/// Bytes of the roadmap arrays of a roadmap with n joints, N nodes and E edges.
size_t arrayBytes(std::uint32_t n, std::uint32_t N, std::uint32_t E) {
  Roadmap shape;
  shape.dof = static_cast<int>(n);
  size_t bytes = 0;
  forEachRoadmapArray(shape, [&](const auto& a, RoadmapItem item, int width, auto, const char*) {
    const size_t items = item == RoadmapItem::Node ? N : item == RoadmapItem::Edge ? E : E / 2;
    bytes += elementSize(a) * items * static_cast<size_t>(width);
  });
  return bytes;
}

}  // namespace

void saveRoadmap(const Roadmap& rm, std::uint64_t setup_hash, const std::string& path) {
  rm.checkLayout(path);
  Writer w;
  for (char c : kMagic) w.put(c);
  w.put(kRoadmapFileVersion);
  w.put(setup_hash);
  w.put(static_cast<std::uint32_t>(rm.dof));
  w.put(static_cast<std::uint32_t>(rm.numNodes()));
  w.put(static_cast<std::uint32_t>(rm.numEdges()));
  w.put(static_cast<std::uint8_t>(rm.has_energy));
  // Connection c: edge 2c from its source to its target (edge 2c + 1 is the reverse).
  for (EdgeId e = 0; e < rm.numEdges(); e += 2) {
    w.put(rm.graph.source(e));
    w.put(rm.graph.target(e));
  }
  forEachRoadmapArray(rm, [&](const auto& a, RoadmapItem, int, auto, const char*) {
    const char* p = bytesOf(a);
    w.buffer().insert(w.buffer().end(), p, p + countOf(a) * elementSize(a));
  });
  SetupHash check;
  check.add(w.buffer().data(), w.buffer().size());
  w.put(check.value());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw Error(path + ": cannot open for writing");
  out.write(w.buffer().data(), static_cast<std::streamsize>(w.buffer().size()));
  if (!out) throw Error(path + ": write failed");
}

Roadmap loadRoadmap(const std::string& path, std::uint64_t expected_hash) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open roadmap file");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parseRoadmap(bytes, path, expected_hash);
}

Roadmap parseRoadmap(std::string_view bytes, const std::string& path, std::uint64_t expected_hash) {
  const std::vector<char> buf(bytes.begin(), bytes.end());
  if (buf.size() < sizeof(kMagic) || std::memcmp(buf.data(), kMagic, sizeof(kMagic)) != 0)
    throw Error(path + ": not an armplan roadmap file");
  if (buf.size() < kHeaderBytes + 8) throw Error(path + ": roadmap file is truncated");
  std::uint32_t version;
  std::memcpy(&version, buf.data() + sizeof(kMagic), 4);
  if (version > kRoadmapFileVersion)
    throw Error(path + ": roadmap file format version " + std::to_string(version) +
                " is newer than this build reads (" + std::to_string(kRoadmapFileVersion) + ")");
  if (version != kRoadmapFileVersion)
    throw Error(path + ": roadmap file format version " + std::to_string(version) +
                " was written by an older armplan (this build reads version " +
                std::to_string(kRoadmapFileVersion) + "); rebuild it (--force) or remove it");
  const size_t body = buf.size() - 8;
  std::uint64_t stored;
  std::memcpy(&stored, buf.data() + body, 8);
  SetupHash check;
  check.add(buf.data(), body);
  Reader r(buf, body, path);
  // Header fields are read before the checksum verdict so truncation reads as truncation.
  (void)r.get<std::array<char, 8>>();
  (void)r.get<std::uint32_t>();
  const auto hash = r.get<std::uint64_t>();
  const auto n = r.get<std::uint32_t>(), N = r.get<std::uint32_t>(), E = r.get<std::uint32_t>();
  if (n == 0 || n > 64 || E % 2 != 0 || N > (1u << 30) || E > (1u << 30))
    throw Error(path + ": roadmap file is corrupted (header)");
  const size_t expected =
      kHeaderBytes + 12 + 1 + 2 * sizeof(NodeId) * (E / 2) + arrayBytes(n, N, E);
  if (body < expected) throw Error(path + ": roadmap file is truncated");
  if (check.value() != stored)
    throw Error(path + ": roadmap file is corrupted (checksum mismatch)");
  if (hash != expected_hash)
    throw Error(path +
                ": roadmap was built for another setup (robot, motors, controller, world "
                "or roadmap parameters changed); rebuild it or remove the file");
  Roadmap rm;
  rm.dof = static_cast<int>(n);
  rm.has_energy = r.get<std::uint8_t>() != 0;
  std::vector<std::pair<NodeId, NodeId>> edges(E);
  for (size_t c = 0; c < E / 2; ++c) {
    const auto a = r.get<NodeId>(), b = r.get<NodeId>();
    if (a < 0 || a >= static_cast<NodeId>(N) || b < 0 || b >= static_cast<NodeId>(N))
      throw Error(path + ": roadmap file is corrupted (edge " + std::to_string(2 * c) + ")");
    edges[2 * c] = {a, b};
    edges[2 * c + 1] = {b, a};
  }
  rm.graph = DirectedGraph(static_cast<int>(N), edges);
  rm.resize(static_cast<int>(N), static_cast<int>(E));
  forEachRoadmapArray(rm, [&](auto& a, RoadmapItem, int, auto, const char*) {
    const size_t bytes = countOf(a) * elementSize(a);
    r.need(bytes);
    if (bytes > 0) std::memcpy(bytesOf(a), buf.data() + r.pos(), bytes);
    r.skip(bytes);
    normalize(a);
  });
  return rm;
}

std::string roadmapToJson(const Roadmap& rm) {
  std::ostringstream os;
  os << "{\n  \"dof\": " << rm.dof << ",\n  \"nodes\": [";
  for (int i = 0; i < rm.numNodes(); ++i) {
    os << (i ? "," : "") << "\n    {\"id\": " << i << ", \"q\": [";
    for (int j = 0; j < rm.dof; ++j) os << (j ? ", " : "") << num(rm.configs(j, i));
    os << "], \"tip\": [" << num(rm.tips(0, i)) << ", " << num(rm.tips(1, i)) << ", "
       << num(rm.tips(2, i)) << "], \"potential\": " << num(rm.potential[static_cast<size_t>(i)])
       << "}";
  }
  os << "\n  ],\n  \"edges\": [";
  for (EdgeId e = 0; e < rm.numEdges(); ++e) {
    const auto i = static_cast<size_t>(e);
    os << (e ? "," : "") << "\n    {\"id\": " << e << ", \"from\": " << rm.graph.source(e)
       << ", \"to\": " << rm.graph.target(e) << ", \"length\": " << num(rm.length[i])
       << ", \"duration\": " << num(rm.duration[i]) << ", \"energy\": " << num(rm.energy[i])
       << ", \"joint_energy\": [";
    for (int j = 0; j < rm.dof; ++j)
      os << (j ? ", " : "")
         << num(rm.joint_energy[i * static_cast<size_t>(rm.dof) + static_cast<size_t>(j)]);
    os << "], \"collision_free\": " << (rm.collision_free[i] ? "true" : "false")
       << ", \"hazard\": " << num(rm.hazard[i]) << ", \"cost\": " << num(rm.cost[i]) << "}";
  }
  os << "\n  ]\n}\n";
  return os.str();
}

}  // namespace armplan
