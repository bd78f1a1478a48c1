#pragma once
/// \file
/// Triangle meshes from files (STL, OBJ, DAE and the other formats assimp reads).

#include <Eigen/Core>
#include <string>

#include "armplan/collision/shape.hpp"
#include "armplan/config.hpp"

namespace armplan {

/// Largest mesh file loadMesh reads [bytes].
inline constexpr unsigned long long kMaxMeshFileBytes = 256ull << 20;

/// Reads every triangle of the file's meshes, placed by the file's node transforms, into one
/// Shape of kind Mesh (vertices at identical positions merged, then multiplied by `scale` per
/// axis). The file's own units are metres; a Collada file's up axis is ignored (z is up, as in
/// URDF). Throws armplan::Error naming the file and the reason: missing or unreadable, not a
/// mesh format, no triangles, larger than kMaxMeshFileBytes, more than kMaxMeshElements
/// vertices or triangles, a non-finite or non-positive scale.
[[nodiscard]] ARMPLAN_API Shape loadMesh(const std::string& path,
                                         const Eigen::Vector3d& scale = Eigen::Vector3d::Ones());

}  // namespace armplan
