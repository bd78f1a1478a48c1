#pragma once
/// \file
/// Roadmap files: a versioned little-endian binary keyed by a hash of everything that shaped the
/// roadmap (robot, motors, controller, integration, world, PRM parameters), with a checksum;
/// and a JSON export of nodes and edges for other tools.
/// Thread safety: the functions are reentrant; concurrent writes to one file are not supported.

#include <cstdint>
#include <string>
#include <string_view>

#include "armplan/collision/world.hpp"
#include "armplan/config.hpp"
#include "armplan/roadmap/prm.hpp"
#include "armplan/roadmap/roadmap.hpp"
#include "armplan/robot/model.hpp"
#include "armplan/sim/edge_simulator.hpp"

namespace armplan {

/// Current roadmap file format version.
inline constexpr std::uint32_t kRoadmapFileVersion = 5;

/// 64-bit FNV-1a accumulator over plain values.
class ARMPLAN_API SetupHash {
 public:
  SetupHash& add(const void* data, size_t bytes);
  SetupHash& add(double v);
  SetupHash& add(std::int64_t v);
  SetupHash& add(std::string_view s);
  [[nodiscard]] std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 1469598103934665603ull;
};

/// Hash of the robot (every DH row, inertial, limit, geometry and friction field, base, tool,
/// payload, gravity), the motors, controller and integration settings (if `sim`), the world
/// (obstacles and hazard zones) and the PRM parameters except the thread count.
[[nodiscard]] ARMPLAN_API std::uint64_t setupHash(const RobotModel& robot, const World& world,
                                                  const PrmParams& prm, const EdgeSimulator* sim);

/// True if `path` is a regular file that starts like a roadmap file written by saveRoadmap (any
/// version): the only kind of existing file armplan overwrites with a roadmap.
[[nodiscard]] ARMPLAN_API bool isRoadmapFile(const std::string& path);

/// Writes the roadmap; throws armplan::Error naming the file on I/O failure.
ARMPLAN_API void saveRoadmap(const Roadmap& roadmap, std::uint64_t setup_hash,
                             const std::string& path);

/// Reads a roadmap written by saveRoadmap. Throws armplan::Error naming the file for a missing,
/// truncated or corrupted file, a newer format version, or a file built for another setup
/// (hash differs from `expected_hash`).
[[nodiscard]] ARMPLAN_API Roadmap loadRoadmap(const std::string& path, std::uint64_t expected_hash);

/// The same for the bytes of such a file; `name` names them in messages.
[[nodiscard]] ARMPLAN_API Roadmap parseRoadmap(std::string_view bytes, const std::string& name,
                                               std::uint64_t expected_hash);

/// JSON with "nodes" (id, q, tip, potential) and "edges" (id, from, to, length, duration,
/// energy, joint_energy, collision_free, hazard, cost). JSON has no infinities: +∞ (a blocked
/// edge's cost, a failed or blocked edge's energy, a forbidden zone's multiplier) is written as
/// the string "inf"; NaN (not computed, e.g. energies without a simulator) as null.
[[nodiscard]] ARMPLAN_API std::string roadmapToJson(const Roadmap& roadmap);

}  // namespace armplan
