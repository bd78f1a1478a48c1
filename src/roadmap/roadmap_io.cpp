#include "armplan/roadmap/roadmap_io.hpp"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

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

 private:
  const std::vector<char>& buf_;
  size_t end_;
  size_t pos_ = 0;
  const std::string& path_;
};

void hashShape(SetupHash& h, const Shape& s) {
  h.add(static_cast<std::int64_t>(s.kind));
  h.add(s.pose.matrix().data(), 16 * sizeof(double));
  h.add(s.size.data(), 3 * sizeof(double));
  h.add(s.radius).add(s.length).add(s.height);
  for (const auto& v : s.polygon) h.add(v.x()).add(v.y());
  for (const auto& v : s.vertices) h.add(v.data(), 3 * sizeof(double));
  for (const auto& t : s.triangles) h.add(t.data(), sizeof(t));
}

/// JSON has no infinities: +∞ (blocked, failed) is the string "inf", −∞ "-inf", NaN (not
/// computed) null.
std::string num(double v) {
  if (std::isnan(v)) return "null";
  if (std::isinf(v)) return v > 0 ? "\"inf\"" : "\"-inf\"";
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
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

void saveRoadmap(const Roadmap& rm, std::uint64_t setup_hash, const std::string& path) {
  Writer w;
  for (char c : kMagic) w.put(c);
  w.put(kRoadmapFileVersion);
  w.put(setup_hash);
  const auto n = static_cast<std::uint32_t>(rm.dof);
  const auto N = static_cast<std::uint32_t>(rm.numNodes());
  const auto E = static_cast<std::uint32_t>(rm.numEdges());
  w.put(n);
  w.put(N);
  w.put(E);
  w.put(static_cast<std::uint8_t>(rm.has_energy));
  w.putDoubles(rm.configs.data(), static_cast<size_t>(n) * N);
  w.putDoubles(rm.tips.data(), 3 * static_cast<size_t>(N));
  w.putDoubles(rm.potential.data(), N);
  for (size_t i = 0; i < N; ++i) {
    w.put(rm.node_free[i]);
    w.putDoubles(rm.node_box[i].lower.data(), 3);
    w.putDoubles(rm.node_box[i].upper.data(), 3);
  }
  if (rm.link_swept.size() != static_cast<size_t>(E / 2) * n)
    throw Error(path + ": the roadmap has no per-link swept boxes to write");
  for (EdgeId e = 0; e < rm.numEdges(); ++e) {
    const auto i = static_cast<size_t>(e);
    w.put(rm.graph.source(e));
    w.put(rm.graph.target(e));
    w.put(rm.reverse[i]);
    w.put(rm.length[i]);
    w.put(rm.duration[i]);
    w.put(rm.energy[i]);
    w.putDoubles(rm.joint_energy.data() + i * n, n);
    w.put(static_cast<std::uint8_t>(rm.energy_status[i]));
    w.put(rm.energy_simulated[i]);
    w.put(rm.collision_free[i]);
    w.put(rm.hazard[i]);
    w.putDoubles(rm.swept[i].lower.data(), 3);
    w.putDoubles(rm.swept[i].upper.data(), 3);
    w.put(rm.cost[i]);
  }
  for (const AabbF& b : rm.link_swept) w.put(b);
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
  constexpr size_t header = sizeof(kMagic) + 4 + 8;
  if (buf.size() < sizeof(kMagic) || std::memcmp(buf.data(), kMagic, sizeof(kMagic)) != 0)
    throw Error(path + ": not an armplan roadmap file");
  if (buf.size() < header + 8) throw Error(path + ": roadmap file is truncated");
  std::uint32_t version;
  std::memcpy(&version, buf.data() + sizeof(kMagic), 4);
  if (version > kRoadmapFileVersion)
    throw Error(path + ": roadmap file format version " + std::to_string(version) +
                " is newer than this build reads (" + std::to_string(kRoadmapFileVersion) + ")");
  if (version != kRoadmapFileVersion)
    throw Error(path + ": unsupported roadmap file format version " + std::to_string(version));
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
  const size_t per_edge = 3 * 4 + 3 * 8 + 8 * n + 3 + 8 + 6 * 8 + 8;
  const size_t expected = header + 12 + 1 +
                          8 * (static_cast<size_t>(n) * N + 4 * static_cast<size_t>(N)) +
                          (1 + 6 * 8) * static_cast<size_t>(N) + per_edge * E +
                          sizeof(AabbF) * n * static_cast<size_t>(E / 2);
  if (n == 0 || n > 64 || body < expected) throw Error(path + ": roadmap file is truncated");
  if (check.value() != stored)
    throw Error(path + ": roadmap file is corrupted (checksum mismatch)");
  if (hash != expected_hash)
    throw Error(path +
                ": roadmap was built for another setup (robot, motors, controller, world "
                "or roadmap parameters changed); rebuild it or remove the file");
  Roadmap rm;
  rm.dof = static_cast<int>(n);
  rm.has_energy = r.get<std::uint8_t>() != 0;
  rm.configs.resize(n, N);
  rm.tips.resize(3, N);
  rm.potential.resize(N);
  r.getDoubles(rm.configs.data(), static_cast<size_t>(n) * N);
  r.getDoubles(rm.tips.data(), 3 * static_cast<size_t>(N));
  r.getDoubles(rm.potential.data(), N);
  rm.node_free.resize(N);
  rm.node_box.resize(N);
  for (size_t i = 0; i < N; ++i) {
    rm.node_free[i] = r.get<std::uint8_t>();
    r.getDoubles(rm.node_box[i].lower.data(), 3);
    r.getDoubles(rm.node_box[i].upper.data(), 3);
  }
  std::vector<std::pair<NodeId, NodeId>> edges(E);
  rm.reverse.resize(E);
  rm.length.resize(E);
  rm.duration.resize(E);
  rm.energy.resize(E);
  rm.joint_energy.resize(static_cast<size_t>(E) * n);
  rm.energy_status.resize(E);
  rm.energy_simulated.resize(E);
  rm.collision_free.resize(E);
  rm.hazard.resize(E);
  rm.swept.resize(E);
  rm.cost.resize(E);
  for (size_t i = 0; i < E; ++i) {
    edges[i].first = r.get<NodeId>();
    edges[i].second = r.get<NodeId>();
    rm.reverse[i] = r.get<EdgeId>();
    if (edges[i].first < 0 || edges[i].first >= static_cast<NodeId>(N) || edges[i].second < 0 ||
        edges[i].second >= static_cast<NodeId>(N) || rm.reverse[i] < 0 ||
        rm.reverse[i] >= static_cast<EdgeId>(E))
      throw Error(path + ": roadmap file is corrupted (edge " + std::to_string(i) + ")");
    rm.length[i] = r.get<double>();
    rm.duration[i] = r.get<double>();
    rm.energy[i] = r.get<double>();
    r.getDoubles(rm.joint_energy.data() + i * n, n);
    rm.energy_status[i] = static_cast<EdgeStatus>(r.get<std::uint8_t>());
    rm.energy_simulated[i] = r.get<std::uint8_t>() != 0 ? 1 : 0;
    rm.collision_free[i] = r.get<std::uint8_t>();
    rm.hazard[i] = r.get<double>();
    r.getDoubles(rm.swept[i].lower.data(), 3);
    r.getDoubles(rm.swept[i].upper.data(), 3);
    rm.cost[i] = r.get<double>();
  }
  rm.link_swept.resize(static_cast<size_t>(E / 2) * n);
  for (AabbF& b : rm.link_swept) b = r.get<AabbF>();
  rm.graph = DirectedGraph(static_cast<int>(N), edges);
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
