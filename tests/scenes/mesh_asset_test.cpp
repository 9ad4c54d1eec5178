#include "bml/scenes/mesh_asset.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>

#include "bml/core/error.hpp"
#include "bml/core/limits.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace {
namespace fs = std::filesystem;
using bml::scenes::load_mesh_asset;

fs::path write(const fs::path& dir, const std::string& name, const std::string& text) {
  const fs::path p = dir / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

Eigen::AlignedBox3f bounds(const bml::sensors::TriangleMesh& m) {
  Eigen::AlignedBox3f b;
  for (size_t k = 0; k < m.vertex_count(); ++k) b.extend(Eigen::Vector3f::Map(&m.vertices[3 * k]));
  return b;
}

// A 2 x 1 x 3 box whose corner is at (10, 20, 5), as OBJ.
std::string box_obj() {
  std::string s = "# box\n";
  for (int i = 0; i < 8; ++i)
    s += "v " + std::to_string(10 + 2 * (i & 1)) + " " + std::to_string(20 + ((i >> 1) & 1)) + " " +
         std::to_string(5 + 3 * ((i >> 2) & 1)) + "\n";
  s += "f 1 3 2\nf 2 3 4\nf 5 6 7\nf 6 8 7\nf 1 2 5\nf 2 6 5\nf 3 7 4\nf 4 7 8\nf 1 5 3\nf 3 5 7\nf 2 4 6\nf 4 8 6\n";
  return s;
}

// A tetrahedron 1 wide, 2 tall along +Y and 1 deep, as glTF with an embedded buffer.
std::string tetra_gltf() {
  return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],
"buffers":[{"byteLength":72,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAAAAAAIA/AAAAAAAAAEAAAAAAAAACAAEAAAABAAMAAAADAAIAAQACAAMA"}],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":24}],
"accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,2,1]},
{"bufferView":1,"componentType":5123,"count":12,"type":"SCALAR"}]})";
}

TEST(MeshAsset, ObjIsMovedToItsBaseCentreAndScaled) {
  const auto dir = bml::test::scratch_dir();
  const auto mesh = load_mesh_asset({write(dir, "box.obj", box_obj()), 0.5, "z"});
  EXPECT_EQ(mesh->triangle_count(), 12u);
  const auto b = bounds(*mesh);
  EXPECT_TRUE(b.min().isApprox(Eigen::Vector3f(-0.5f, -0.25f, 0.0f))) << b.min().transpose();
  EXPECT_TRUE(b.max().isApprox(Eigen::Vector3f(0.5f, 0.25f, 1.5f))) << b.max().transpose();
}

TEST(MeshAsset, YUpGltfStandsUpInTheWorld) {
  const auto dir = bml::test::scratch_dir();
  const auto mesh = load_mesh_asset({write(dir, "tetra.gltf", tetra_gltf()), 1.0, "y"});
  EXPECT_EQ(mesh->triangle_count(), 4u);
  const Eigen::Vector3f size = bounds(*mesh).sizes();
  // Body-to-world: +Z forward becomes +X, +X becomes +Y, +Y up becomes +Z.
  EXPECT_TRUE(size.isApprox(Eigen::Vector3f(1, 1, 2))) << size.transpose();
  const auto flat = load_mesh_asset({dir / "tetra.gltf", 1.0, "z"});
  EXPECT_TRUE(bounds(*flat).sizes().isApprox(Eigen::Vector3f(1, 2, 1)));
}

TEST(MeshAsset, AsciiPlyLoadsAndQuadsAreTriangulated) {
  const auto dir = bml::test::scratch_dir();
  const auto p = write(dir, "quad.ply",
                       "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                       "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                       "0 0 0\n1 0 0\n1 0 1\n0 0 1\n4 0 1 2 3\n");
  const auto mesh = load_mesh_asset({p, 1.0, "z"});
  EXPECT_EQ(mesh->triangle_count(), 2u);
}

TEST(MeshAsset, SameFileAndOptionsShareOneMesh) {
  const auto dir = bml::test::scratch_dir();
  const auto p = write(dir, "box.obj", box_obj());
  EXPECT_EQ(load_mesh_asset({p, 1.0, "z"}), load_mesh_asset({p, 1.0, "z"}));
  EXPECT_NE(load_mesh_asset({p, 1.0, "z"}), load_mesh_asset({p, 2.0, "z"}));
}

// Every malformed file is an InputError whose one line starts with the file's name.
TEST(MeshAsset, MalformedFilesAreInputErrorsNamingTheFile) {
  const auto dir = bml::test::scratch_dir();
  std::string binary_ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  binary_ply += std::string(20, '\0');  // 36 bytes of vertices expected, then the face
  const std::vector<fs::path> corpus = {
      write(dir, "empty.obj", ""),
      write(dir, "garbage.obj", std::string("\x01\x02\xff\xfe garbage \x7f", 14)),
      write(dir, "nan.obj", "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n"),
      write(dir, "index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n"),
      write(dir, "points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"),
      write(dir, "truncated.ply", binary_ply),
      write(dir, "huge.obj", "v 0 0 0\nv 1e30 0 0\nv 0 1 0\nf 1 2 3\n"),
      write(dir, "truncated.gltf", tetra_gltf().substr(0, 200)),
      write(dir, "text.fbx", "this is not an fbx file\n"),
      dir / "missing.obj",
  };
  for (const auto& p : corpus) {
    try {
      (void)load_mesh_asset({p, 1.0, "z"});
      ADD_FAILURE() << p << ": accepted";
    } catch (const bml::InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(p.string() + ": ", 0), 0u) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
}

TEST(MeshAsset, FilesOverTheFileCapAreRefused) {
  const auto dir = bml::test::scratch_dir();
  const auto p = write(dir, "box.obj", box_obj());
  const auto saved = bml::process_limits();
  auto small = saved;
  small.max_file_bytes = 64;
  bml::set_process_limits(small);
  EXPECT_THROW((void)load_mesh_asset({p, 3.0, "z"}), bml::InputError);
  bml::set_process_limits(saved);
}

TEST(MeshAsset, MakeHumanBaseMeshIsAPersonSizedOccluder) {
  BML_REQUIRE_SHARED(obj, "body/makehuman/3dobjs/base.obj");
  // MakeHuman's units are decimetres, Y up.
  const auto mesh = load_mesh_asset({obj, 0.1, "y"});
  EXPECT_GT(mesh->triangle_count(), 10000u);
  const Eigen::Vector3f size = bounds(*mesh).sizes();
  EXPECT_GT(size.z(), 1.4f);
  EXPECT_LT(size.z(), 2.1f);
  EXPECT_LT(size.x(), 1.0f);  // the rest pose faces +X: shallow front to back
}

}  // namespace
