// Point clouds (.xyz, .ply) and OctoMap files (.bt, .ot) into points and occupancy shapes.
#include "armplan/collision/point_cloud_io.hpp"

#include <octomap/AbstractOcTree.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <sstream>

#include "../util/bounded_file.hpp"
#include "armplan/collision/occupancy.hpp"
#include "armplan/error.hpp"

namespace armplan {
namespace {

std::string extensionOf(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (char& ch : e) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return e;
}

void add(std::vector<Eigen::Vector3d>& out, const Eigen::Vector3d& p, const std::string& where) {
  if (!p.allFinite() || p.cwiseAbs().maxCoeff() > kMaxWorldExtent)
    throw Error(where + ": coordinates must be finite and within ±" +
                std::to_string(kMaxWorldExtent) + " m");
  if (out.size() >= kMaxScanPoints)
    throw Error(where + ": more than " + std::to_string(kMaxScanPoints) + " points");
  out.push_back(p);
}

std::vector<Eigen::Vector3d> readXyz(const std::string& path, const std::string& text) {
  std::vector<Eigen::Vector3d> out;
  std::istringstream in(text);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    Eigen::Vector3d p;
    std::string rest;
    if (!(fields >> p.x() >> p.y() >> p.z()) || (fields >> rest))
      throw Error(path + ":" + std::to_string(number) + ": expected three numbers `x y z`");
    add(out, p, path + ":" + std::to_string(number));
  }
  return out;
}

std::vector<Eigen::Vector3d> readPly(const std::string& path, const std::string& data) {
  // Header: format, the vertex element and its properties (x, y, z among them).
  const size_t end = data.find("end_header");
  if (data.rfind("ply", 0) != 0 || end == std::string::npos)
    throw Error(path + ": not a PLY file (no `ply` ... `end_header` header)");
  std::istringstream header(data.substr(0, end));
  std::string line, format;
  long long vertices = -1;
  bool in_vertex = false, before_vertex = true;
  struct Property {
    std::string type, name;
  };
  std::vector<Property> props;
  while (std::getline(header, line)) {
    std::istringstream f(line);
    std::string word;
    f >> word;
    if (word == "format") {
      f >> format;
    } else if (word == "element") {
      std::string name;
      long long count = 0;
      f >> name >> count;
      in_vertex = name == "vertex";
      if (in_vertex) {
        vertices = count;
        before_vertex = false;
      } else if (before_vertex && count > 0) {
        throw Error(path + ": the vertex element must come first");
      }
    } else if (word == "property" && in_vertex) {
      Property p;
      f >> p.type;
      if (p.type == "list") throw Error(path + ": list properties of vertices are not supported");
      f >> p.name;
      props.push_back(p);
    }
  }
  if (vertices < 0) throw Error(path + ": no vertex element");
  if (vertices > static_cast<long long>(kMaxScanPoints))
    throw Error(path + ": " + std::to_string(vertices) + " vertices, more than the limit of " +
                std::to_string(kMaxScanPoints));
  int ix = -1, iy = -1, iz = -1;
  for (size_t k = 0; k < props.size(); ++k) {
    if (props[k].name == "x") ix = static_cast<int>(k);
    if (props[k].name == "y") iy = static_cast<int>(k);
    if (props[k].name == "z") iz = static_cast<int>(k);
  }
  if (ix < 0 || iy < 0 || iz < 0) throw Error(path + ": vertices need x, y and z properties");
  size_t body = data.find('\n', end);
  body = body == std::string::npos ? data.size() : body + 1;
  std::vector<Eigen::Vector3d> out;
  out.reserve(static_cast<size_t>(vertices));
  if (format == "ascii") {
    std::istringstream in(data.substr(body));
    for (long long v = 0; v < vertices; ++v) {
      std::vector<double> values(props.size());
      for (double& x : values)
        if (!(in >> x)) throw Error(path + ": vertex " + std::to_string(v) + ": too few values");
      add(out,
          {values[static_cast<size_t>(ix)], values[static_cast<size_t>(iy)],
           values[static_cast<size_t>(iz)]},
          path + ": vertex " + std::to_string(v));
    }
    return out;
  }
  if (format != "binary_little_endian")
    throw Error(path + ": PLY format '" + format + "' (expected ascii or binary_little_endian)");
  auto sizeOf = [&](const std::string& t) -> size_t {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" ||
        t == "float32")
      return 4;
    if (t == "double" || t == "float64") return 8;
    throw Error(path + ": unknown PLY property type '" + t + "'");
  };
  size_t stride = 0;
  std::vector<size_t> offset;
  for (const Property& p : props) {
    offset.push_back(stride);
    stride += sizeOf(p.type);
  }
  if (data.size() - body < stride * static_cast<size_t>(vertices))
    throw Error(path + ": the file ends before its " + std::to_string(vertices) + " vertices");
  auto coordinate = [&](const char* at, int k) {
    const std::string& t = props[static_cast<size_t>(k)].type;
    if (t == "float" || t == "float32") {
      float f;
      std::memcpy(&f, at + offset[static_cast<size_t>(k)], 4);
      return static_cast<double>(f);
    }
    if (t == "double" || t == "float64") {
      double d;
      std::memcpy(&d, at + offset[static_cast<size_t>(k)], 8);
      return d;
    }
    throw Error(path + ": x, y and z must be float or double");
  };
  for (long long v = 0; v < vertices; ++v) {
    const char* at = data.data() + body + static_cast<size_t>(v) * stride;
    add(out, {coordinate(at, ix), coordinate(at, iy), coordinate(at, iz)},
        path + ": vertex " + std::to_string(v));
  }
  return out;
}

}  // namespace

std::vector<Eigen::Vector3d> loadPointCloud(const std::string& path) {
  const std::string ext = extensionOf(path);
  if (ext != ".xyz" && ext != ".ply")
    throw Error(path + ": unknown point-cloud format '" + ext + "' (expected .xyz or .ply)");
  const std::string data = detail::readBoundedFile(path, "point-cloud", kMaxPointCloudFileBytes);
  return ext == ".xyz" ? readXyz(path, data) : readPly(path, data);
}

Shape loadOctomap(const std::string& path) {
  const std::string ext = extensionOf(path);
  if (ext != ".bt" && ext != ".ot")
    throw Error(path + ": unknown OctoMap format '" + ext + "' (expected .bt or .ot)");
  const std::string data = detail::readBoundedFile(path, "OctoMap", kMaxPointCloudFileBytes);
  std::istringstream in(data);
  std::unique_ptr<octomap::OcTree> tree;
  if (ext == ".bt") {
    tree = std::make_unique<octomap::OcTree>(0.1);
    if (!tree->readBinary(in)) throw Error(path + ": not a binary OctoMap (.bt) file");
  } else {
    std::unique_ptr<octomap::AbstractOcTree> any(octomap::AbstractOcTree::read(in));
    auto* t = dynamic_cast<octomap::OcTree*>(any.get());
    if (!t) throw Error(path + ": not an OctoMap OcTree (.ot) file");
    any.release();
    tree.reset(t);
  }
  const double s = tree->getResolution();
  if (!(s >= kMinVoxelSize && s <= kMaxVoxelSize))
    throw Error(path + ": resolution " + std::to_string(s) + " m outside [" +
                std::to_string(kMinVoxelSize) + ", " + std::to_string(kMaxVoxelSize) + "]");
  // Occupied leaves, pruned ones (bigger than a cell) expanded into the cells they cover.
  std::vector<Eigen::Vector3d> centres;
  const unsigned depth = tree->getTreeDepth();
  for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it) {
    if (!tree->isNodeOccupied(*it)) continue;
    const unsigned span = 1u << (depth - it.getDepth());
    if (centres.size() + static_cast<size_t>(span) * span * span > kMaxOccupancyVoxels)
      throw Error(path + ": more than " + std::to_string(kMaxOccupancyVoxels) + " occupied cells");
    const double half = 0.5 * it.getSize();
    const Eigen::Vector3d lo(it.getX() - half, it.getY() - half, it.getZ() - half);
    for (unsigned a = 0; a < span; ++a)
      for (unsigned b = 0; b < span; ++b)
        for (unsigned c = 0; c < span; ++c)
          centres.push_back(lo + s * Eigen::Vector3d(a + 0.5, b + 0.5, c + 0.5));
  }
  return occupancyFromPoints(centres, s);
}

}  // namespace armplan
