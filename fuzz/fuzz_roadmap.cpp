// libFuzzer harness for roadmap files: any bytes must either load, pass recheckRoadmap and be
// usable, or raise armplan::Error; a crash, a hang, a sanitizer report or any other exception is
// a bug. The harness stamps the expected setup hash and a valid checksum onto every input, so
// mutations reach the structure and geometry checks behind them. With ARMPLAN_FUZZ_SEED=FILE it
// writes a seed roadmap to FILE and exits. Build with scripts/fuzz.sh.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "armplan/error.hpp"
#include "armplan/roadmap/prm.hpp"
#include "armplan/roadmap/roadmap_io.hpp"
#include "armplan/robot/presets.hpp"

namespace {

using namespace armplan;

struct Fixture {
  RobotModel arm{planarArm({0.5, 0.4}, {1.0, 1.0}, 0.02)};
  World world;
  PrmParams prm;
  std::uint64_t hash = 0;
  Fixture() {
    Obstacle box{"box", {}};
    box.shape.pose.translation() = Eigen::Vector3d(0.6, 0.4, 0.0);
    box.shape.size = Eigen::Vector3d(0.1, 0.3, 1.0);
    world.obstacles.push_back(box);
    prm.nodes = 12;
    prm.k = 4;
    prm.threads = 1;
    hash = setupHash(arm, world, prm, nullptr);
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* seed = std::getenv("ARMPLAN_FUZZ_SEED")) {
    const Fixture& f = fixture();
    const CollisionChecker checker(f.arm, f.world);
    saveRoadmap(buildRoadmap(checker, f.prm, {}), f.hash, seed);
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 64 * 1024 || size < 8 + 4 + 8 + 8) return 0;
  const Fixture& f = fixture();
  std::string bytes(reinterpret_cast<const char*>(data), size);
  std::memcpy(bytes.data() + 12, &f.hash, 8);  // the setup hash after magic and version
  SetupHash check;
  check.add(bytes.data(), bytes.size() - 8);
  const std::uint64_t sum = check.value();
  std::memcpy(bytes.data() + bytes.size() - 8, &sum, 8);
  try {
    Roadmap rm = parseRoadmap(bytes, "fuzz.roadmap", f.hash);
    const CollisionChecker checker(f.arm, f.world);
    recheckRoadmap(rm, checker, f.prm);
  } catch (const Error&) {
  }
  return 0;
}
