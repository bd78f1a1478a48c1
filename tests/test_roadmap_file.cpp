// Roadmap files and the roadmap's array layout: round trips, every kind of bad file, the
// re-check of an untrusted roadmap, and every listed array through resizing, the layout check
// and the file.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <fstream>
#include <limits>
#include <tuple>
#include <type_traits>

#include "armplan/error.hpp"
#include "armplan/roadmap/prm.hpp"
#include "armplan/roadmap/roadmap_io.hpp"
#include "roadmap_fixtures.hpp"

using namespace armplan;
using namespace armplan::test;

TEST(RoadmapFile, RoundTripAndEveryKindOfBadFile) {
  const RobotModel arm = planar3();
  const World world = clutter();
  const CollisionChecker checker(arm, world);
  const EdgeSimulator sim = thesisSim(arm);
  PrmParams p;
  p.nodes = 20;
  const Roadmap rm = buildRoadmap(checker, p, {}, &sim);
  const std::uint64_t hash = setupHash(arm, world, p, &sim);
  const std::string path =
      ::testing::TempDir() + "/armplan_roadmap_" + std::to_string(::getpid()) + ".bin";
  saveRoadmap(rm, hash, path);
  const Roadmap back = loadRoadmap(path, hash);
  EXPECT_EQ(back.configs, rm.configs);
  EXPECT_EQ(back.tips, rm.tips);
  EXPECT_EQ(back.energy, rm.energy);
  EXPECT_EQ(back.joint_energy, rm.joint_energy);
  EXPECT_EQ(back.cost, rm.cost);
  EXPECT_EQ(back.collision_free, rm.collision_free);
  EXPECT_EQ(back.reverse, rm.reverse);
  EXPECT_EQ(back.energy_simulated, rm.energy_simulated);
  ASSERT_EQ(back.numEdges(), rm.numEdges());
  for (EdgeId e = 0; e < rm.numEdges(); ++e) {
    EXPECT_EQ(back.graph.source(e), rm.graph.source(e));
    EXPECT_EQ(back.swept[static_cast<size_t>(e)].lower, rm.swept[static_cast<size_t>(e)].lower);
  }
  auto expectError = [&](const std::string& file, std::uint64_t h, const char* what) {
    try {
      (void)loadRoadmap(file, h);
      ADD_FAILURE() << "expected an error containing '" << what << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
    }
  };
  // Another setup: a moved obstacle changes the hash.
  World moved = world;
  moved.obstacles[0].shape.pose.translation().x() += 0.01;
  expectError(path, setupHash(arm, moved, p, &sim), "another setup");
  PrmParams p2 = p;
  p2.seed = 77;
  EXPECT_NE(setupHash(arm, world, p2, &sim), hash);
  p2 = p;
  p2.threads = 2;
  EXPECT_EQ(setupHash(arm, world, p2, &sim), hash);  // threads do not change the roadmap
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto write = [&](const std::string& name, const std::string& content) {
    const std::string f = ::testing::TempDir() + "/" + std::to_string(::getpid()) + "_" + name;
    std::ofstream(f, std::ios::binary) << content;
    return f;
  };
  expectError(write("trunc.bin", bytes.substr(0, bytes.size() / 2)), hash, "truncated");
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  expectError(write("flip.bin", flipped), hash, "corrupted");
  std::string newer = bytes;
  newer[8] = 9;
  expectError(write("newer.bin", newer), hash, "newer");
  std::string older = bytes;
  older[8] = static_cast<char>(kRoadmapFileVersion - 1);
  expectError(write("older.bin", older), hash, "older armplan");
  expectError(write("junk.bin", "hello world, not a roadmap"), hash, "not an armplan roadmap");
  expectError(::testing::TempDir() + "/does_not_exist.bin", hash, "cannot open");
  // JSON export names every node and edge.
  const std::string json = roadmapToJson(rm);
  EXPECT_NE(json.find("\"nodes\""), std::string::npos);
  EXPECT_NE(json.find("\"id\": " + std::to_string(rm.numEdges() - 1) + ", \"from\""),
            std::string::npos);
  // +∞ (blocked edges) and NaN (not computed) stay distinguishable.
  Roadmap marked = rm;
  marked.cost[0] = std::numeric_limits<double>::infinity();
  marked.energy[0] = std::numeric_limits<double>::quiet_NaN();
  const std::string j0 = roadmapToJson(marked);
  const size_t edge0 = j0.find("{\"id\": 0, \"from\"");
  ASSERT_NE(edge0, std::string::npos);
  const std::string line = j0.substr(edge0, j0.find('}', edge0) - edge0);
  EXPECT_NE(line.find("\"energy\": null"), std::string::npos) << line;
  EXPECT_NE(line.find("\"cost\": \"inf\""), std::string::npos) << line;
  std::remove(path.c_str());
}

namespace {

template <class T>
std::string bytesOf(const std::vector<T>& a) {
  return {reinterpret_cast<const char*>(a.data()), a.size() * sizeof(T)};
}
template <class M>
std::string bytesOf(const M& a) {
  return {reinterpret_cast<const char*>(a.data()),
          static_cast<size_t>(a.size()) * sizeof(typename M::Scalar)};
}
template <class T>
void growByOne(std::vector<T>& a) {
  a.emplace_back();
}
template <class M>
void growByOne(M& a) {
  a.conservativeResize(a.rows(), a.cols() + 1);
}

/// A roadmap with every array filled by a build with energies.
Roadmap builtRoadmap() {
  const RobotModel arm = planar3();
  const CollisionChecker checker(arm, clutter());
  const EdgeSimulator sim = thesisSim(arm, EnergyEvaluation::Fast);
  PrmParams p;
  p.nodes = 25;
  return buildRoadmap(checker, p, {}, &sim);
}

}  // namespace

// The array list of forEachRoadmapArray drives resizing, the layout check and the file: each
// listed array is checked here through all three, so an array added to the list is covered
// without a line more; RoadmapLayout.ListsEveryMember fails for a member left off the list.
TEST(RoadmapLayout, EveryListedArrayIsResizedCheckedAndStored) {
  const Roadmap rm = builtRoadmap();
  const int N = rm.numNodes(), E = rm.numEdges();
  ASSERT_NO_THROW(rm.checkLayout("built"));
  const std::string path =
      ::testing::TempDir() + "/armplan_layout_" + std::to_string(::getpid()) + ".bin";
  saveRoadmap(rm, 1, path);
  const Roadmap back = loadRoadmap(path, 1);
  std::remove(path.c_str());
  std::vector<std::string> names;
  forEachRoadmapArray(
      rm, [&](const auto& a, RoadmapItem item, int width, auto fill, const char* name) {
        names.emplace_back(name);
        // The file stores it bit for bit.
        forEachRoadmapArray(back, [&](const auto& b, RoadmapItem, int, auto, const char* other) {
          if (std::string(other) == name) {
            EXPECT_EQ(bytesOf(b), bytesOf(a)) << name;
          }
        });
        // Resizing keeps the entries and fills the new ones.
        Roadmap grown = rm;
        grown.resize(N + 2, E + 4);
        forEachRoadmapArray(grown, [&](const auto& g, RoadmapItem, int, auto, const char* other) {
          if (std::string(other) != name) return;
          const std::string old = bytesOf(a), now = bytesOf(g);
          ASSERT_GT(now.size(), old.size()) << name;
          EXPECT_EQ(now.substr(0, old.size()), old) << name;
          const size_t items = item == RoadmapItem::Node ? 2 : item == RoadmapItem::Edge ? 4 : 2;
          using Fill = decltype(fill);
          const size_t bytes = sizeof(Fill);
          ASSERT_EQ(now.size() - old.size(), items * static_cast<size_t>(width) * bytes) << name;
          const std::string f(reinterpret_cast<const char*>(&fill), bytes);
          for (size_t k = old.size(); k < now.size(); k += bytes)
            EXPECT_EQ(now.substr(k, bytes), f) << name << " entry " << (k - old.size()) / bytes;
        });
        EXPECT_EQ(grown.reverse.size(), static_cast<size_t>(E + 4));
        for (size_t e = 0; e < grown.reverse.size(); ++e)
          EXPECT_EQ(grown.reverse[e], static_cast<EdgeId>(e ^ 1u));
        // One entry too many is named by the layout check and refused by the file writer.
        Roadmap wrong = rm;
        forEachRoadmapArray(wrong, [&](auto& w, RoadmapItem, int, auto, const char* other) {
          if (std::string(other) == name) growByOne(w);
        });
        try {
          wrong.checkLayout("here");
          ADD_FAILURE() << name << ": a wrong size passed";
        } catch (const Error& e) {
          EXPECT_NE(std::string(e.what()).find(std::string("here: the roadmap's ") + name),
                    std::string::npos)
              << e.what();
        }
        EXPECT_THROW(saveRoadmap(wrong, 1, path), Error) << name;
      });
  EXPECT_GE(names.size(), 16u);
}

TEST(RoadmapLayout, ListsEveryMember) {
  // Roadmap's members are the listed arrays plus dof, graph, reverse and has_energy: their
  // byte ranges must tile the struct up to alignment padding.
  Roadmap rm;
  const char* base = reinterpret_cast<const char*>(&rm);
  std::vector<std::tuple<size_t, size_t, size_t>> ranges;  // offset, size, alignment
  auto add = [&](const auto& member) {
    ranges.emplace_back(static_cast<size_t>(reinterpret_cast<const char*>(&member) - base),
                        sizeof(member), alignof(std::remove_cvref_t<decltype(member)>));
  };
  forEachRoadmapArray(rm, [&](const auto& a, RoadmapItem, int, auto, const char*) { add(a); });
  add(rm.dof);
  add(rm.graph);
  add(rm.reverse);
  add(rm.has_energy);
  std::sort(ranges.begin(), ranges.end());
  size_t end = 0;
  for (const auto& [offset, size, align] : ranges) {
    EXPECT_LT(offset - end, align)  // more than padding before this member
        << "bytes " << end << " to " << offset << " of Roadmap are a member the list lacks";
    end = offset + size;
  }
  EXPECT_LT(sizeof(Roadmap) - end, alignof(Roadmap)) << "Roadmap ends with a member the list lacks";
}

TEST(RoadmapFile, UntrustedRoadmapIsRecheckedLikeAFreshBuild) {
  // A roadmap whose geometry was edited (a valid checksum proves nothing about intent) gets
  // every flag and box back from the checks; broken structure is refused, naming it.
  const RobotModel arm = planar3();
  const CollisionChecker checker(arm, clutter());
  PrmParams p;
  p.nodes = 60;
  p.seed = 4;
  const Roadmap rm = buildRoadmap(checker, p, {});
  Roadmap edited = rm;
  int blocked = 0;
  for (size_t e = 0; e < edited.collision_free.size(); ++e) {
    blocked += edited.collision_free[e] == 0;
    edited.collision_free[e] = 1;
    edited.swept[e] = Aabb{};
    edited.length[e] = 0.0;
  }
  ASSERT_GT(blocked, 0);
  for (auto& f : edited.node_free) f = 1;
  for (auto& b : edited.node_box) b = Aabb{};
  for (auto& b : edited.link_swept) b = AabbF{};
  edited.potential.assign(edited.potential.size(), 0.0);
  recheckRoadmap(edited, checker, p);
  EXPECT_EQ(edited.collision_free, rm.collision_free);
  EXPECT_EQ(edited.node_free, rm.node_free);
  EXPECT_EQ(edited.length, rm.length);
  EXPECT_EQ(edited.potential, rm.potential);
  for (size_t e = 0; e < rm.swept.size(); ++e) {
    EXPECT_EQ(edited.swept[e].lower, rm.swept[e].lower);
    EXPECT_EQ(edited.swept[e].upper, rm.swept[e].upper);
  }
  for (size_t k = 0; k < rm.link_swept.size(); ++k)
    EXPECT_EQ(edited.link_swept[k].lower[0], rm.link_swept[k].lower[0]);
  auto refused = [&](Roadmap bad, const char* what) {
    try {
      recheckRoadmap(bad, checker, p);
      ADD_FAILURE() << "expected an error containing '" << what << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  Roadmap r1 = rm;
  r1.reverse[3] = 7;
  refused(r1, "reverse");
  Roadmap r2 = rm;
  r2.configs(0, 5) = 40.0;
  refused(r2, "joint limits");
  Roadmap r3 = rm;
  r3.energy[2] = -1.0;
  refused(r3, "energy");
  // Regeneration makes negative energies legitimate; −∞ never is.
  Roadmap r5 = r3;
  r5.joint_energy[2 * static_cast<size_t>(r5.dof)] = -0.5;
  EXPECT_NO_THROW(recheckRoadmap(r5, checker, p, true));
  r5.energy[2] = -std::numeric_limits<double>::infinity();
  EXPECT_THROW(recheckRoadmap(r5, checker, p, true), Error);
  Roadmap r4 = rm;
  r4.duration[2] = 0.0;
  refused(r4, "duration");
}
