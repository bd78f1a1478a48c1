// The simulation, roadmap, costs and trajectory sections of a scenario file.
#include "sections.hpp"

namespace armplan::yaml {

void simulationSection(const Ctx& c, const YAML::Node& n, Scenario& s) {
  const MapNode sm(c, n, "simulation",
                   {"dt", "electrical", "regeneration", "regeneration_efficiency", "energy",
                    "evaluation", "plant"});
  s.locations["simulation"] = c.loc(sm.node());
  if (sm.has("dt")) {
    s.simulation.dt = positiveNumber(c, sm.get("dt"), "simulation.dt");
    s.locations["simulation.dt"] = c.loc(sm.get("dt"));
  }
  if (sm.has("electrical")) {
    const std::string e = string(c, sm.get("electrical"), "simulation.electrical");
    if (e == "dynamic")
      s.simulation.electrical = ElectricalModel::Dynamic;
    else if (e == "quasi_static")
      s.simulation.electrical = ElectricalModel::QuasiStatic;
    else if (e == "auto")
      s.simulation.electrical = ElectricalModel::Auto;
    else
      c.fail(sm.get("electrical"), "simulation.electrical",
             "expected dynamic, quasi_static or auto, got '" + e + "'");
  }
  if (sm.has("regeneration"))
    s.simulation.regeneration = boolean(c, sm.get("regeneration"), "simulation.regeneration");
  if (sm.has("regeneration_efficiency")) {
    s.simulation.regeneration_efficiency =
        number(c, sm.get("regeneration_efficiency"), "simulation.regeneration_efficiency");
    if (s.simulation.regeneration_efficiency < 0 || s.simulation.regeneration_efficiency > 1)
      c.fail(sm.get("regeneration_efficiency"), "simulation.regeneration_efficiency",
             "must be in [0, 1]");
  }
  if (sm.has("energy")) s.energy = boolean(c, sm.get("energy"), "simulation.energy");
  if (sm.has("evaluation")) {
    const std::string e = string(c, sm.get("evaluation"), "simulation.evaluation");
    if (e == "eager")
      s.simulation.evaluation = EnergyEvaluation::Eager;
    else if (e == "fast")
      s.simulation.evaluation = EnergyEvaluation::Fast;
    else if (e == "lazy")
      s.simulation.evaluation = EnergyEvaluation::Lazy;
    else
      c.fail(sm.get("evaluation"), "simulation.evaluation",
             "expected eager, fast or lazy, got '" + e + "'");
  }
  if (sm.has("plant")) {
    const MapNode pm(c, sm.get("plant"), "simulation.plant",
                     {"payload_mass", "payload_com", "mass_scale", "friction_scale"});
    PlantMismatch& p = s.simulation.plant;
    // A value in [lo, hi] (lo excluded when open_lo); `range` spells the interval.
    auto bounded = [&](const char* key, double lo, double hi, bool open_lo, const char* range) {
      const std::string field = std::string("simulation.plant.") + key;
      const double v = number(c, pm.get(key), field);
      if (v < lo || (open_lo && v == lo) || v > hi)
        c.fail(pm.get(key), field,
               std::string("must be in ") + range + ", got " + pm.get(key).Scalar());
      return v;
    };
    if (pm.has("payload_mass"))
      p.payload_mass = bounded("payload_mass", 0.0, 1e4, false, "[0, 10000] kg");
    if (pm.has("payload_com")) {
      p.payload_com = vec3(c, pm.get("payload_com"), "simulation.plant.payload_com");
      if (p.payload_com.cwiseAbs().maxCoeff() > kMaxRobotDimension)
        c.fail(pm.get("payload_com"), "simulation.plant.payload_com",
               "must lie within 10000 m of the tool frame");
    }
    if (pm.has("mass_scale")) p.mass_scale = bounded("mass_scale", 0.0, 1e3, true, "(0, 1000]");
    if (pm.has("friction_scale"))
      p.friction_scale = bounded("friction_scale", 0.0, 1e3, false, "[0, 1000]");
  }
}

void roadmapSection(const Ctx& c, const MapNode& m, Scenario& s) {
  if (m.has("roadmap")) {
    s.locations["roadmap"] = c.loc(m.get("roadmap"));
    const MapNode rm(c, m.get("roadmap"), "roadmap",
                     {"sampler", "nodes", "k", "radius", "seed", "resolution", "tip_cell",
                      "conservative", "attempts_per_node", "file"});
    if (rm.has("sampler")) {
      try {
        s.roadmap.sampler = samplerFromName(string(c, rm.get("sampler"), "roadmap.sampler"));
      } catch (const Error& e) {
        c.fail(rm.get("sampler"), "roadmap.sampler", e.what());
      }
    }
    for (const char* key : {"nodes", "k", "radius", "resolution"})
      if (rm.has(key)) s.locations[std::string("roadmap.") + key] = c.loc(rm.get(key));
    if (rm.has("nodes"))
      s.roadmap.nodes = static_cast<int>(integer(c, rm.get("nodes"), "roadmap.nodes", 0, 2000000));
    if (rm.has("k")) s.roadmap.k = static_cast<int>(integer(c, rm.get("k"), "roadmap.k", 1, 1000));
    if (rm.has("radius")) s.roadmap.radius = positiveNumber(c, rm.get("radius"), "roadmap.radius");
    if (rm.has("seed"))
      s.roadmap.seed =
          static_cast<std::uint64_t>(integer(c, rm.get("seed"), "roadmap.seed", 0, (1ll << 62)));
    if (rm.has("resolution"))
      s.roadmap.resolution = positiveNumber(c, rm.get("resolution"), "roadmap.resolution");
    if (rm.has("tip_cell"))
      s.roadmap.tip_cell = positiveNumber(c, rm.get("tip_cell"), "roadmap.tip_cell");
    if (rm.has("conservative"))
      s.roadmap.conservative = boolean(c, rm.get("conservative"), "roadmap.conservative");
    if (rm.has("attempts_per_node"))
      s.roadmap.attempts_per_node = static_cast<int>(
          integer(c, rm.get("attempts_per_node"), "roadmap.attempts_per_node", 1, 100000));
    if (rm.has("file")) {
      s.roadmap_file = string(c, rm.get("file"), "roadmap.file");
      s.locations["roadmap.file"] = c.loc(rm.get("file"));
    }
  }
  if (m.has("costs")) {
    const MapNode cm(c, m.get("costs"), "costs", {"energy", "length", "time"});
    if (cm.has("energy")) s.costs.energy = nonNegativeNumber(c, cm.get("energy"), "costs.energy");
    if (cm.has("length")) s.costs.length = nonNegativeNumber(c, cm.get("length"), "costs.length");
    if (cm.has("time")) s.costs.time = nonNegativeNumber(c, cm.get("time"), "costs.time");
    if (s.costs.energy == 0 && s.costs.length == 0 && s.costs.time == 0)
      c.fail(cm.node(), "costs", "at least one weight must be > 0");
  }
}

void trajectorySection(const Ctx& c, const YAML::Node& n, Scenario& s) {
  const MapNode tm(c, n, "trajectory", {"mode", "time_weight"});
  if (tm.has("mode")) {
    const std::string mode = string(c, tm.get("mode"), "trajectory.mode");
    if (mode == "smooth")
      s.trajectory.mode = TrajectoryMode::Smooth;
    else if (mode == "rest_to_rest")
      s.trajectory.mode = TrajectoryMode::RestToRest;
    else
      c.fail(tm.get("mode"), "trajectory.mode",
             "expected smooth or rest_to_rest, got '" + mode + "'");
  }
  if (tm.has("time_weight"))
    s.trajectory.time_weight =
        nonNegativeNumber(c, tm.get("time_weight"), "trajectory.time_weight");
}

}  // namespace armplan::yaml
