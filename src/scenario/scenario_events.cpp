// The start and goal targets and the events section of a scenario file.
#include <set>

#include "armplan/collision/checker.hpp"
#include "sections.hpp"

namespace armplan::yaml {

Target target(const Ctx& c, const YAML::Node& n, const std::string& field, size_t dof) {
  const MapNode m(c, n, field, {"q", "tip"});
  if (m.has("q") == m.has("tip"))
    c.fail(n, field, "give exactly one of q (joint values) or tip (position)");
  Target t;
  if (m.has("q")) {
    const auto v = numbers(c, m.get("q"), m.field("q"), dof);
    t.q = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  } else {
    t.tip = vec3(c, m.get("tip"), m.field("tip"));
  }
  return t;
}

namespace {

Event event(const Ctx& c, const YAML::Node& n, const std::string& field) {
  const std::vector<std::string> effects = {"add_obstacle",    "move_obstacle", "resize_obstacle",
                                            "remove_obstacle", "add_hazard",    "sense_cloud"};
  std::vector<std::string> keys = {"name", "at"};
  keys.insert(keys.end(), effects.begin(), effects.end());
  const MapNode m(c, n, field, keys);
  Event e;
  e.location = c.loc(n);
  e.name = m.has("name") ? string(c, m.get("name"), m.field("name")) : field;
  const MapNode at(c, m.required("at"), m.field("at"), {"path_index", "time", "distance"});
  if ((at.has("path_index") ? 1 : 0) + (at.has("time") ? 1 : 0) + (at.has("distance") ? 1 : 0) != 1)
    c.fail(at.node(), at.path(), "give exactly one of path_index, time or distance");
  if (at.has("path_index")) {
    e.trigger.kind = EventTrigger::Kind::PathIndex;
    e.trigger.path_index =
        static_cast<int>(integer(c, at.get("path_index"), at.field("path_index"), 0, 1000000));
  } else if (at.has("time")) {
    e.trigger.kind = EventTrigger::Kind::Time;
    e.trigger.time = nonNegativeNumber(c, at.get("time"), at.field("time"));
  } else {
    e.trigger.kind = EventTrigger::Kind::Distance;
    e.trigger.distance = nonNegativeNumber(c, at.get("distance"), at.field("distance"));
  }
  int count = 0;
  for (const auto& k : effects) count += m.has(k) ? 1 : 0;
  if (count != 1) c.fail(n, field, "give exactly one effect: " + join(effects));
  if (m.has("add_obstacle")) {
    e.effect.kind = EventEffect::Kind::AddObstacle;
    e.effect.obstacle = obstacle(c, m.get("add_obstacle"), m.field("add_obstacle"));
  } else if (m.has("move_obstacle")) {
    e.effect.kind = EventEffect::Kind::MoveObstacle;
    const MapNode mm(c, m.get("move_obstacle"), m.field("move_obstacle"), {"name", "xyz", "rpy"});
    e.effect.target = string(c, mm.required("name"), mm.field("name"));
    if (!mm.has("xyz") && !mm.has("rpy")) c.fail(mm.node(), mm.path(), "give xyz and/or rpy");
    // A part not given keeps the obstacle's current value.
    if (mm.has("xyz")) e.effect.xyz = vec3(c, mm.get("xyz"), mm.field("xyz"));
    if (mm.has("rpy")) e.effect.rotation = rpy(vec3(c, mm.get("rpy"), mm.field("rpy")));
  } else if (m.has("resize_obstacle")) {
    e.effect.kind = EventEffect::Kind::ResizeObstacle;
    const MapNode rm(c, m.get("resize_obstacle"), m.field("resize_obstacle"),
                     {"name", "size", "radius", "length", "height", "scale"});
    e.effect.target = string(c, rm.required("name"), rm.field("name"));
    if (rm.has("size")) e.effect.size = vec3(c, rm.get("size"), rm.field("size"));
    if (rm.has("radius")) e.effect.radius = positiveNumber(c, rm.get("radius"), rm.field("radius"));
    if (rm.has("length")) e.effect.length = positiveNumber(c, rm.get("length"), rm.field("length"));
    if (rm.has("height")) e.effect.height = positiveNumber(c, rm.get("height"), rm.field("height"));
    if (rm.has("scale")) e.effect.scale = positiveNumber(c, rm.get("scale"), rm.field("scale"));
    if (!rm.has("size") && !rm.has("radius") && !rm.has("length") && !rm.has("height") &&
        !rm.has("scale"))
      c.fail(rm.node(), rm.path(), "give size, radius, length, height or scale");
  } else if (m.has("remove_obstacle")) {
    e.effect.kind = EventEffect::Kind::RemoveObstacle;
    const MapNode rm(c, m.get("remove_obstacle"), m.field("remove_obstacle"), {"name"});
    e.effect.target = string(c, rm.required("name"), rm.field("name"));
  } else if (m.has("sense_cloud")) {
    // A depth scan: returns from a file (.xyz, .ply) or listed, and the sensor origin.
    e.effect.kind = EventEffect::Kind::SenseCloud;
    const MapNode sm(c, m.get("sense_cloud"), m.field("sense_cloud"),
                     {"obstacle", "file", "points", "origin", "max_range"});
    e.effect.target = string(c, sm.required("obstacle"), sm.field("obstacle"));
    e.effect.origin = vec3(c, sm.required("origin"), sm.field("origin"));
    if (sm.has("max_range"))
      e.effect.max_range = positiveNumber(c, sm.get("max_range"), sm.field("max_range"));
    e.effect.points = scanPoints(c, sm);
  } else {
    e.effect.kind = EventEffect::Kind::AddHazard;
    e.effect.hazard = hazard(c, m.get("add_hazard"), m.field("add_hazard"));
  }
  return e;
}

}  // namespace

void eventsSection(const Ctx& c, const YAML::Node& n, const std::set<std::string>& names,
                   Scenario& s) {
  const YAML::Node& es = n;
  if (!es.IsSequence()) c.fail(es, "events", "expected a list");
  std::set<std::string> live = names;
  for (size_t i = 0; i < es.size(); ++i) {
    const std::string f = "events[" + std::to_string(i) + "]";
    Event e = event(c, es[i], f);
    const auto& eff = e.effect;
    if (eff.kind == EventEffect::Kind::AddObstacle) {
      if (!live.insert(eff.obstacle.name).second)
        c.fail(es[i], f, "obstacle '" + eff.obstacle.name + "' already exists");
    } else if (eff.kind != EventEffect::Kind::AddHazard) {
      if (!live.count(eff.target))
        c.fail(es[i], f, "no obstacle named '" + eff.target + "' exists at this event");
      if (eff.kind == EventEffect::Kind::RemoveObstacle) live.erase(eff.target);
    }
    if (eff.kind == EventEffect::Kind::SenseCloud && !s.robot.base_shapes.empty()) {
      // Returns from the robot's own base are left out, as MotionPlanner::integrateScan does
      // (on the map's grid: its latest shape by that name, from the world or an event).
      const Shape* map = nullptr;
      if (const auto k = s.world.findObstacle(eff.target)) map = &s.world.obstacles[*k].shape;
      for (const Event& before : s.events)
        if (before.effect.kind == EventEffect::Kind::AddObstacle &&
            before.effect.obstacle.name == eff.target)
          map = &before.effect.obstacle.shape;
      if (map && map->kind == Shape::Kind::Occupancy)
        e.effect.points = withoutBaseReturns(RobotModel(s.robot), *map, e.effect.points);
    }
    s.events.push_back(std::move(e));
  }
}

}  // namespace armplan::yaml
