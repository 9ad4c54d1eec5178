#pragma once
// Triangle meshes imported through assimp (OBJ, PLY, glTF/GLB, FBX, STL, ...)
// for mesh occluders. The imported mesh is in the world frame (Z up, metres),
// with the centre of its bounding box's base at the origin, so that a mesh
// occluder is placed like a box: by the centre of its base and a yaw.
#include <bml/sensors/triangle_mesh.hpp>
#include <filesystem>
#include <memory>

namespace bml::scenes {

struct MeshImport {
  std::filesystem::path file;
  double scale = 1.0;  // file units to metres
  // The asset's up axis: "z" (the world's), or "y" (glTF and most exports: +Y up, +Z forward),
  // converted with the body-to-world rotation of bodies/frames.hpp.
  std::string up_axis = "z";
};

// Caps on what one asset may hold.
constexpr size_t kMaxMeshTriangles = 10'000'000;
constexpr size_t kMaxMeshVertices = 10'000'000;

// Imports and caches (by file, size, modification time and options; thread-safe) one mesh.
// InputError naming the file for an unreadable, truncated or malformed file, a mesh with no
// triangles, non-finite or out-of-range data, or more than the caps.
std::shared_ptr<const sensors::TriangleMesh> load_mesh_asset(const MeshImport& import);

}  // namespace bml::scenes
