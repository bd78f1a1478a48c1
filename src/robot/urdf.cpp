// URDF robots read with urdfdom into joint placements and link shapes.
#include "armplan/robot/urdf.hpp"

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>

#include "../util/bounded_file.hpp"
#include "../util/utf8.hpp"
#include "armplan/collision/mesh_io.hpp"
#include "armplan/error.hpp"
#include "srdf.hpp"

namespace armplan {
namespace {

/// urdfdom reports why it refuses a file through console_bridge: collect the errors while it
/// parses (console_bridge's handler is global, hence the lock).
class ErrorCapture : public console_bridge::OutputHandler {
 public:
  ErrorCapture() { console_bridge::useOutputHandler(this); }
  ~ErrorCapture() override { console_bridge::restorePreviousOutputHandler(); }
  ErrorCapture(const ErrorCapture&) = delete;
  ErrorCapture& operator=(const ErrorCapture&) = delete;
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level < console_bridge::CONSOLE_BRIDGE_LOG_ERROR) return;
    if (!text_.empty()) text_ += "; ";
    text_ += text;
  }
  [[nodiscard]] const std::string& text() const { return text_; }

 private:
  std::string text_;
};

std::mutex& consoleMutex() {
  static std::mutex m;
  return m;
}

Eigen::Isometry3d isometry(const urdf::Pose& p) {
  double x = 0, y = 0, z = 0, w = 1;
  p.rotation.getQuaternion(x, y, z, w);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return T;
}

/// Names elements as "file:line: <tag name="...">" for errors.
class Locator {
 public:
  Locator(std::string source, const TiXmlElement* robot)
      : source_(std::move(source)), robot_(robot) {}
  [[nodiscard]] std::string operator()(const char* tag, const std::string& name) const {
    for (const TiXmlElement* e = robot_->FirstChildElement(tag); e != nullptr;
         e = e->NextSiblingElement(tag))
      if (const char* n = e->Attribute("name"); n != nullptr && name == n)
        return source_ + ":" + std::to_string(e->Row()) + ": <" + tag + " name=\"" + name + "\">";
    return source_ + ": <" + tag + " name=\"" + name + "\">";
  }
  [[nodiscard]] const std::string& source() const { return source_; }

 private:
  std::string source_;
  const TiXmlElement* robot_;
};

RigidBodyInertia inertiaOf(const urdf::Inertial& in) {
  const Eigen::Isometry3d T = isometry(in.origin);
  Eigen::Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  return {in.mass, T.translation(), T.linear() * I * T.linear().transpose()};
}

std::string meshPath(const std::string& name, const std::string& directory) {
  std::string p = name;
  if (p.rfind("package://", 0) == 0)
    throw Error("mesh '" + name +
                "': package:// names need a ROS package path; give the file relative to the "
                "URDF's folder");
  if (p.rfind("file://", 0) == 0) p = p.substr(7);
  const std::filesystem::path fp(p);
  return fp.is_absolute() ? p : (std::filesystem::path(directory) / fp).string();
}

Shape shapeOf(const urdf::Geometry& g, const std::string& directory) {
  Shape s;
  switch (g.type) {
    case urdf::Geometry::SPHERE:
      s.kind = Shape::Kind::Sphere;
      s.radius = static_cast<const urdf::Sphere&>(g).radius;
      break;
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(g);
      s.kind = Shape::Kind::Box;
      s.size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(g);
      s.kind = Shape::Kind::Cylinder;
      s.radius = c.radius;
      s.length = c.length;
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(g);
      s = loadMesh(meshPath(m.filename, directory),
                   Eigen::Vector3d(m.scale.x, m.scale.y, m.scale.z));
      break;
    }
  }
  return s;
}

}  // namespace

RobotSpec parseUrdf(const std::string& xml, const UrdfOptions& options, const std::string& source,
                    const std::string& directory) {
  if (!(options.continuous_range > 0.0 && options.continuous_range <= kMaxJointLimit))
    throw Error(source + ": continuous_range must be in (0, " + std::to_string(kMaxJointLimit) +
                "] rad");
  if (!(options.acceleration > 0.0) || !std::isfinite(options.acceleration))
    throw Error(source + ": acceleration must be finite and > 0");
  // TinyXML (under urdfdom too) trusts UTF-8 lead bytes and can read past the end of text that
  // is not UTF-8, so such text is refused first.
  if (xml.find('\0') != std::string::npos) throw Error(source + ": not a URDF (holds a NUL byte)");
  if (!validUtf8(xml)) throw Error(source + ": not a URDF (not valid UTF-8)");
  TiXmlDocument doc;
  doc.Parse(xml.c_str(), nullptr, TIXML_ENCODING_UTF8);
  if (doc.Error())
    throw Error(source + ":" + std::to_string(doc.ErrorRow()) + ":" +
                std::to_string(doc.ErrorCol()) + ": not well-formed XML: " + doc.ErrorDesc());
  const TiXmlElement* root = doc.RootElement();
  if (root == nullptr || root->ValueStr() != "robot")
    throw Error(source + ": not a URDF (the root element must be <robot>)");
  const Locator where(source, root);

  // The joints must form a tree: one parent per link, no link its own ancestor. urdfdom builds
  // its links with shared pointers before it checks this, so a cycle would leak there.
  {
    std::map<std::string, std::pair<std::string, std::string>> parent;  // child -> (parent, joint)
    for (const TiXmlElement* j = root->FirstChildElement("joint"); j != nullptr;
         j = j->NextSiblingElement("joint")) {
      const TiXmlElement* pe = j->FirstChildElement("parent");
      const TiXmlElement* ce = j->FirstChildElement("child");
      const char* pl = pe != nullptr ? pe->Attribute("link") : nullptr;
      const char* cl = ce != nullptr ? ce->Attribute("link") : nullptr;
      const char* jn = j->Attribute("name");
      if (pl == nullptr || cl == nullptr || jn == nullptr) continue;  // urdfdom reports it
      const std::string at =
          source + ":" + std::to_string(j->Row()) + ": <joint name=\"" + jn + "\">";
      if (std::string(pl) == cl) throw Error(at + ": link '" + cl + "' is its own parent");
      if (const auto [it, added] = parent.try_emplace(cl, pl, jn); !added)
        throw Error(at + ": link '" + cl + "' already has the parent joint '" + it->second.second +
                    "' (a closed chain: armplan models serial chains)");
    }
    for (const auto& [link, up] : parent) {
      std::string l = up.first;
      for (size_t steps = 0; parent.contains(l); ++steps) {
        if (l == link || steps > parent.size())
          throw Error(where("link", link) + ": the joints form a closed chain through link '" +
                      link + "' (armplan models serial chains)");
        l = parent.at(l).first;
      }
    }
  }

  urdf::ModelInterfaceSharedPtr model;
  {
    const std::lock_guard lock(consoleMutex());
    const ErrorCapture capture;
    try {
      model = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
      throw Error(source + ": not a valid URDF: " + e.what());
    }
    if (!model)
      throw Error(source + ": not a valid URDF: " +
                  (capture.text().empty() ? std::string("urdfdom refused it") : capture.text()));
  }

  // The chain, walked up from the tip.
  const std::string base_name =
      options.base_link.empty() ? model->getRoot()->name : options.base_link;
  const urdf::LinkConstSharedPtr base = model->getLink(base_name);
  if (!base) throw Error(source + ": base_link: there is no link '" + base_name + "'");
  std::string tip_name = options.tip_link;
  if (tip_name.empty()) {
    std::vector<std::string> leaves;
    std::function<void(const urdf::Link&)> walk = [&](const urdf::Link& l) {
      if (l.child_links.empty()) leaves.push_back(l.name);
      for (const auto& c : l.child_links) walk(*c);
    };
    walk(*base);
    if (leaves.size() != 1) {
      std::string list;
      for (const auto& l : leaves) list += (list.empty() ? "'" : ", '") + l + "'";
      throw Error(source + ": tip_link: link '" + base_name + "' has " +
                  std::to_string(leaves.size()) + " leaf links (" + list + "); choose one");
    }
    tip_name = leaves.front();
  }
  const urdf::LinkConstSharedPtr tip = model->getLink(tip_name);
  if (!tip) throw Error(source + ": tip_link: there is no link '" + tip_name + "'");
  std::vector<urdf::JointConstSharedPtr> chain;
  for (urdf::LinkConstSharedPtr l = tip; l->name != base_name; l = l->getParent()) {
    if (!l->parent_joint)
      throw Error(source + ": tip_link: link '" + tip_name + "' is not below link '" + base_name +
                  "'");
    chain.push_back(l->parent_joint);
  }
  std::reverse(chain.begin(), chain.end());
  std::set<std::string> chain_joints;
  for (const auto& j : chain) chain_joints.insert(j->name);

  RobotSpec spec;
  spec.name = model->getName().empty() ? "robot" : model->getName();
  spec.gravity = Eigen::Vector3d(0.0, 0.0, -9.81);  // URDF and ROS: z up
  RigidBodyInertia body;                            // the current link, fixed children merged
  std::vector<Shape> shapes;                        // its collision shapes, in its frame
  Eigen::Isometry3d pending = Eigen::Isometry3d::Identity();  // current link ← fixed descendant
  std::map<std::string, int> link_index;  // URDF link → the model link it is part of

  // Merges a link rigidly attached to the current moving link (at `pose` in its frame), with
  // the links fixed to it off the chain.
  std::function<void(const urdf::Link&, const Eigen::Isometry3d&)> absorb =
      [&](const urdf::Link& link, const Eigen::Isometry3d& pose) {
        link_index[link.name] = static_cast<int>(spec.joints.size()) - 1;
        if (link.inertial) mergeInto(body, inertiaOf(*link.inertial), pose);
        for (const auto& c : link.collision_array) {
          if (!c || !c->geometry) continue;
          try {
            Shape s = shapeOf(*c->geometry, directory);
            s.pose = pose * isometry(c->origin);
            shapes.push_back(std::move(s));
          } catch (const Error& e) {
            throw Error(where("link", link.name) + ": collision: " + e.what());
          }
        }
        for (const auto& cj : link.child_joints) {
          if (chain_joints.contains(cj->name)) continue;
          if (cj->type != urdf::Joint::FIXED)
            throw Error(where("joint", cj->name) +
                        ": a moving joint branches off the chain from '" + base_name + "' to '" +
                        tip_name +
                        "' (armplan models serial chains: choose a tip link beyond it, or remove "
                        "it)");
          absorb(*model->getLink(cj->child_link_name),
                 pose * isometry(cj->parent_to_joint_origin_transform));
        }
      };
  // The base link's collision shapes and those of the links fixed to it (in the base frame).
  std::set<std::string> base_links;
  std::function<void(const urdf::Link&, const Eigen::Isometry3d&)> onBase =
      [&](const urdf::Link& link, const Eigen::Isometry3d& pose) {
        base_links.insert(link.name);
        for (const auto& c : link.collision_array) {
          if (!c || !c->geometry) continue;
          try {
            Shape s = shapeOf(*c->geometry, directory);
            s.pose = pose * isometry(c->origin);
            spec.base_shapes.push_back(std::move(s));
          } catch (const Error& e) {
            throw Error(where("link", link.name) + ": collision: " + e.what());
          }
        }
        for (const auto& cj : link.child_joints)
          if (!chain_joints.contains(cj->name) && cj->type == urdf::Joint::FIXED)
            onBase(*model->getLink(cj->child_link_name),
                   pose * isometry(cj->parent_to_joint_origin_transform));
      };
  onBase(*base, Eigen::Isometry3d::Identity());
  auto flush = [&] {
    if (spec.joints.empty()) return;
    JointSpec& j = spec.joints.back();
    j.mass = body.mass;
    j.com = body.com;
    j.inertia = body.inertia;
    j.geometry.kind = LinkGeometry::Kind::Shapes;
    j.geometry.shapes = shapes;
  };

  for (const auto& joint : chain) {
    const Eigen::Isometry3d origin = isometry(joint->parent_to_joint_origin_transform);
    const urdf::Link& child = *model->getLink(joint->child_link_name);
    if (joint->type == urdf::Joint::FIXED) {
      pending = pending * origin;
      if (spec.joints.empty())
        onBase(child, pending);
      else
        absorb(child, pending);
      continue;
    }
    const std::string at = where("joint", joint->name);
    if (joint->type != urdf::Joint::REVOLUTE && joint->type != urdf::Joint::CONTINUOUS &&
        joint->type != urdf::Joint::PRISMATIC)
      throw Error(at +
                  ": floating and planar joints are not supported (serial chains of "
                  "revolute, continuous and prismatic joints only)");
    if (joint->mimic)
      throw Error(at + ": mimic joints are not supported (every joint is planned independently)");
    flush();
    JointSpec j;
    j.name = joint->name;
    j.type = joint->type == urdf::Joint::PRISMATIC ? JointType::Prismatic : JointType::Revolute;
    j.placement = JointPlacement{pending * origin,
                                 Eigen::Vector3d(joint->axis.x, joint->axis.y, joint->axis.z)};
    j.limits.acceleration = options.acceleration;
    if (joint->type == urdf::Joint::CONTINUOUS) {
      j.limits.lower = -options.continuous_range;
      j.limits.upper = options.continuous_range;
    } else {
      if (!joint->limits) throw Error(at + ": <limit> is required for this joint type");
      j.limits.lower = joint->limits->lower;
      j.limits.upper = joint->limits->upper;
    }
    if (joint->limits) {
      if (!(joint->limits->velocity > 0.0))
        throw Error(at + ": <limit velocity> must be > 0, got " +
                    std::to_string(joint->limits->velocity));
      j.limits.velocity = joint->limits->velocity;
      if (joint->limits->effort > 0.0) j.limits.effort = joint->limits->effort;
    }
    if (joint->dynamics) {
      j.viscous_friction = joint->dynamics->damping;
      j.coulomb_friction = joint->dynamics->friction;
    }
    spec.joints.push_back(std::move(j));
    body = RigidBodyInertia{};
    shapes.clear();
    pending = Eigen::Isometry3d::Identity();
    absorb(child, pending);
  }
  if (spec.joints.empty())
    throw Error(source + ": no revolute, continuous or prismatic joint between '" + base_name +
                "' and '" + tip_name + "'");
  flush();
  spec.tool = pending;
  if (!options.srdf.empty())
    spec.allowed_collisions =
        detail::srdfDisabledCollisions(options.srdf, [&](const std::string& name) {
          if (!model->getLink(name)) return std::optional<int>();
          if (base_links.contains(name)) return std::optional<int>(kBaseLink);
          const auto it = link_index.find(name);
          return std::optional<int>(it == link_index.end() ? detail::kOffChain : it->second);
        });
  try {
    (void)RobotModel(spec);
  } catch (const Error& e) {
    throw Error(source + ": " + e.what());
  }
  return spec;
}

RobotSpec loadUrdf(const std::string& path, const UrdfOptions& options) {
  const std::string text = detail::readBoundedFile(path, "URDF", kMaxUrdfBytes);
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  return parseUrdf(text, options, path, dir.empty() ? "." : dir.string());
}

}  // namespace armplan
