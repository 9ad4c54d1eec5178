#include "bml/scenes/mesh_asset.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fmt/format.h>

#include <assimp/Importer.hpp>
#include <bml/bodies/frames.hpp>
#include <bml/core/error.hpp>
#include <bml/core/limits.hpp>
#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <tuple>

namespace bml::scenes {
namespace fs = std::filesystem;
namespace {

using Key = std::tuple<std::string, uintmax_t, int64_t, double, std::string>;

sensors::TriangleMesh import_mesh(const MeshImport& in) {
  const std::string name = in.file.string();
  const auto fail = [&](const std::string& what) { throw InputError(name + ": " + what); };
  check_file_size(in.file);
  Assimp::Importer importer;
  // Points and lines are dropped; node transforms are baked into the vertices.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene =
      importer.ReadFile(name, aiProcess_Triangulate | aiProcess_SortByPType | aiProcess_PreTransformVertices |
                                  aiProcess_ValidateDataStructure);
  if (!scene) {
    std::string why = importer.GetErrorString();
    std::replace(why.begin(), why.end(), '\n', ' ');
    fail("not a readable mesh: " + why);
  }
  if ((scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) || scene->mNumMeshes == 0 || !scene->mMeshes)
    fail("no triangle mesh in the file");

  sensors::TriangleMesh m;
  size_t vertices = 0, triangles = 0;
  for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
    vertices += scene->mMeshes[i]->mNumVertices;
    triangles += scene->mMeshes[i]->mNumFaces;
  }
  if (vertices > kMaxMeshVertices || triangles > kMaxMeshTriangles)
    fail(fmt::format("{} vertices and {} triangles, over the caps of {} and {}", vertices, triangles,
                     kMaxMeshVertices, kMaxMeshTriangles));
  m.vertices.reserve(3 * vertices);
  m.triangles.reserve(3 * triangles);

  // World-frame vertices of every mesh, then their triangles (faces other than triangles are skipped).
  const Eigen::Matrix3d up = in.up_axis == "y" ? bodies::body_to_world_rotation() : Eigen::Matrix3d::Identity();
  for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
    const aiMesh* mesh = scene->mMeshes[i];
    const uint32_t base = static_cast<uint32_t>(m.vertex_count());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        fail(fmt::format("mesh {} vertex {}: non-finite coordinate", i, v));
      const Eigen::Vector3d w = in.scale * (up * Eigen::Vector3d(p.x, p.y, p.z));
      if (!w.allFinite() || w.cwiseAbs().maxCoeff() > 1e6)
        fail(fmt::format("mesh {} vertex {}: farther than 1000 km from the origin", i, v));
      m.add_vertex(w.cast<float>());
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;
      for (int k = 0; k < 3; ++k)
        if (face.mIndices[k] >= mesh->mNumVertices)
          fail(fmt::format("mesh {} face {}: vertex index {} out of range", i, f, face.mIndices[k]));
      m.add_triangle(base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]);
    }
  }
  if (m.triangle_count() == 0) fail("no triangles in the file");

  // The base's centre (bounding box centre in x, y; its lowest z) becomes the origin.
  Eigen::AlignedBox3f box;
  for (size_t k = 0; k < m.vertex_count(); ++k) box.extend(Eigen::Vector3f::Map(&m.vertices[3 * k]));
  const Eigen::Vector3f origin(box.center().x(), box.center().y(), box.min().z());
  for (size_t k = 0; k < m.vertex_count(); ++k) Eigen::Vector3f::Map(&m.vertices[3 * k]) -= origin;
  return m;
}

}  // namespace

std::shared_ptr<const sensors::TriangleMesh> load_mesh_asset(const MeshImport& in) {
  if (in.up_axis != "z" && in.up_axis != "y")
    throw InputError(in.file.string() + ": up axis '" + in.up_axis + "': expected z or y");
  if (!(in.scale > 0) || !std::isfinite(in.scale))
    throw InputError(in.file.string() + ": scale must be a positive number");
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(in.file, ec);
  const uintmax_t size = fs::file_size(in.file, ec);
  if (ec) throw InputError(in.file.string() + ": cannot read the mesh: " + ec.message());
  const auto mtime = fs::last_write_time(in.file, ec).time_since_epoch().count();
  const Key key{canonical.string(), size, static_cast<int64_t>(mtime), in.scale, in.up_axis};

  static std::mutex mutex;
  static std::map<Key, std::shared_ptr<const sensors::TriangleMesh>> cache;
  {
    std::lock_guard lock(mutex);
    if (auto it = cache.find(key); it != cache.end()) return it->second;
  }
  auto mesh = std::make_shared<const sensors::TriangleMesh>(import_mesh(in));
  std::lock_guard lock(mutex);
  return cache.emplace(key, std::move(mesh)).first->second;
}

}  // namespace bml::scenes
