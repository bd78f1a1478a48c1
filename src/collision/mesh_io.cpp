// Loading triangle meshes (STL, OBJ, DAE) with assimp into shapes.
#include "armplan/collision/mesh_io.hpp"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <system_error>

#include "armplan/error.hpp"

namespace armplan {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw Error("mesh file '" + path + "': " + why);
}

void collect(const aiScene& scene, const aiNode& node, const aiMatrix4x4& parent,
             const Eigen::Vector3d& scale, const std::string& path, Shape& out) {
  const aiMatrix4x4 T = parent * node.mTransformation;
  for (unsigned k = 0; k < node.mNumMeshes; ++k) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[k]];
    if (!(mesh.mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    if (out.vertices.size() + mesh.mNumVertices > kMaxMeshElements ||
        out.triangles.size() + mesh.mNumFaces > kMaxMeshElements)
      fail(path, "more than " + std::to_string(kMaxMeshElements) + " vertices or triangles");
    const int base = static_cast<int>(out.vertices.size());
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D p = T * mesh.mVertices[v];
      out.vertices.emplace_back(scale.x() * p.x, scale.y() * p.y, scale.z() * p.z);
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;
      out.triangles.push_back({base + static_cast<int>(face.mIndices[0]),
                               base + static_cast<int>(face.mIndices[1]),
                               base + static_cast<int>(face.mIndices[2])});
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c)
    collect(scene, *node.mChildren[c], T, scale, path, out);
}

}  // namespace

Shape loadMesh(const std::string& path, const Eigen::Vector3d& scale) {
  if (!scale.allFinite() || (scale.array() <= 0.0).any())
    fail(path, "scale must be finite and > 0 on every axis");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail(path, "no such file");
  if (std::filesystem::file_size(path, ec) > kMaxMeshFileBytes)
    fail(path, "larger than " + std::to_string(kMaxMeshFileBytes) + " bytes");
  Assimp::Importer importer;
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                              aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr)
    fail(path, std::string("cannot be read as a mesh: ") + importer.GetErrorString());
  Shape out;
  out.kind = Shape::Kind::Mesh;
  collect(*scene, *scene->mRootNode, aiMatrix4x4(), scale, path, out);
  if (out.triangles.empty()) fail(path, "holds no triangles");
  // One vertex per position (formats such as STL repeat them per triangle).
  std::map<std::array<double, 3>, int> index;
  std::vector<int> remap(out.vertices.size());
  std::vector<Eigen::Vector3d> unique;
  for (size_t i = 0; i < out.vertices.size(); ++i) {
    const Eigen::Vector3d& v = out.vertices[i];
    const auto [it, added] =
        index.try_emplace({v.x(), v.y(), v.z()}, static_cast<int>(unique.size()));
    if (added) unique.push_back(v);
    remap[i] = it->second;
  }
  out.vertices = std::move(unique);
  for (auto& t : out.triangles)
    for (int& k : t) k = remap[static_cast<size_t>(k)];
  try {
    validateShape(out, "mesh file '" + path + "'");
  } catch (const Error& e) {
    throw Error(e.what());
  }
  return out;
}

}  // namespace armplan
