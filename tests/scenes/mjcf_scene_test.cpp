#include "bml/scenes/mjcf_scene.hpp"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cstring>
#include <fstream>
#include <memory>

#include "bml/testsupport/shared_data.hpp"

namespace {

mjModel* load(const bml::scenes::MjcfScene& scene, std::string& error) {
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  auto add = [&](const std::string& name, const std::string& bytes) {
    mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(bytes.size()));
    std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), name.c_str())], bytes.data(), bytes.size());
  };
  add("s.xml", scene.xml);
  for (const auto& [name, bytes] : scene.files) add(name, bytes);
  char err[1000] = {0};
  mjModel* m = mj_loadXML("s.xml", vfs.get(), err, sizeof err);
  mj_deleteVFS(vfs.get());
  error = err;
  return m;
}

TEST(MjcfScene, MujocoAcceptsTheSceneAndDynamicBoxesFall) {
  bml::scenes::SceneSpec s;
  s.clutter.count = 10;
  s.clutter.dynamic_fraction = 1.0;
  const auto layout = bml::scenes::sample_layout(s, bml::sensors::SensorSpec{}, 3, 0);
  std::string error;
  mjModel* m = load(bml::scenes::scene_mjcf(layout), error);
  ASSERT_NE(m, nullptr) << error;
  EXPECT_EQ(m->nmocap, 1);
  EXPECT_EQ(m->nbody, 1 + 10 + 1);
  mjData* d = mj_makeData(m);
  const int box = mj_name2id(m, mjOBJ_BODY, "clutter_0");
  ASSERT_GE(box, 0);
  mj_forward(m, d);
  const double z0 = d->xpos[3 * box + 2];
  for (int i = 0; i < 1000; ++i) mj_step(m, d);
  const double z1 = d->xpos[3 * box + 2];
  EXPECT_LT(z1, z0 - 0.3);  // fell
  EXPECT_GT(z1, 0.0);       // and rests on the ground
  mj_deleteData(d);
  mj_deleteModel(m);
}

// An octahedron 1 m wide and tall standing on its lower tip at (10, 0, 3), and a flat 2 x 2 m quad.
bml::scenes::OccluderSpec mesh_occluder(const std::filesystem::path& dir, bool flat, bool dynamic) {
  const auto file = dir / (flat ? "quad.obj" : "octa.obj");
  std::ofstream(file) << (flat ? "v 0 0 0\nv 2 0 0\nv 2 2 0\nv 0 2 0\nf 1 2 3\nf 1 3 4\n"
                               : "v 0.5 0 0\nv -0.5 0 0\nv 0 0.5 0\nv 0 -0.5 0\nv 0 0 0.5\nv 0 0 -0.5\n"
                                 "f 1 3 5\nf 3 2 5\nf 2 4 5\nf 4 1 5\nf 3 1 6\nf 2 3 6\nf 4 2 6\nf 1 4 6\n");
  bml::scenes::OccluderSpec o;
  o.kind = "mesh";
  o.mesh_file.text = file.string();
  o.mesh_file.resolved = file;
  o.position_m = {10, 0, 3};
  o.dynamic = dynamic;
  return o;
}

TEST(MjcfScene, MeshOccludersCollideThroughTheirHull) {
  const auto dir = bml::test::scratch_dir();
  bml::scenes::SceneSpec s;
  s.clutter.count = 0;
  s.occluders = {mesh_occluder(dir, false, true), mesh_occluder(dir, true, false)};
  s.occluders[1].position_m = {-10, 0, 0};
  const auto layout = bml::scenes::sample_layout(s, bml::sensors::SensorSpec{}, 3, 0);
  ASSERT_EQ(layout.occluders.size(), 2u);
  EXPECT_TRUE(layout.occluders[0].size.isApprox(Eigen::Vector3d(1, 1, 1)));
  std::string error;
  mjModel* m = load(bml::scenes::scene_mjcf(layout), error);
  ASSERT_NE(m, nullptr) << error;
  EXPECT_EQ(m->nmesh, 1);  // the flat quad collides as a thin box
  mjData* d = mj_makeData(m);
  const int body = mj_name2id(m, mjOBJ_BODY, "mesh_0");
  ASSERT_GE(body, 0);
  mj_forward(m, d);
  EXPECT_NEAR(d->xpos[3 * body + 2], 3.0, 1e-9);  // the body frame is the mesh's base
  for (int i = 0; i < 3000; ++i) mj_step(m, d);
  // It fell 3 m and lies on the ground: its lowest vertex is at z = 0 (within contact softness).
  double lowest = INFINITY;
  const Eigen::Quaterniond q(d->xquat[4 * body], d->xquat[4 * body + 1], d->xquat[4 * body + 2], d->xquat[4 * body + 3]);
  const Eigen::Vector3d x(d->xpos[3 * body], d->xpos[3 * body + 1], d->xpos[3 * body + 2]);
  for (size_t k = 0; k < layout.occluders[0].mesh->vertex_count(); ++k)
    lowest = std::min(lowest, (q * Eigen::Vector3f::Map(&layout.occluders[0].mesh->vertices[3 * k]).cast<double>() + x).z());
  EXPECT_NEAR(lowest, 0.0, 0.02);
  mj_deleteData(d);
  mj_deleteModel(m);
}

// Boxes dropped on uneven ground come to rest on the height field where the rays see the
// terrain (their lowest corner on it): row and column order, scale and offset of MuJoCo's height field match Terrain.
TEST(MjcfScene, BoxesRestOnTheTerrainsHeightField) {
  bml::scenes::SceneSpec s;
  s.ground.kind = "heightfield";
  s.ground.amplitude_m = 1.0;
  s.ground.wavelength_m = 30;
  s.ground.slope_deg = 3;
  s.ground.slope_azimuth_deg = 70;
  s.clutter.count = 12;
  s.clutter.dynamic_fraction = 1.0;
  s.clutter.min_size_m = 0.3;
  s.clutter.max_size_m = 0.6;
  bml::scenes::validate(s);
  const auto layout = bml::scenes::sample_layout(s, bml::sensors::SensorSpec{}, 3, 0);
  std::string error;
  mjModel* m = load(bml::scenes::scene_mjcf(layout), error);
  ASSERT_NE(m, nullptr) << error;
  EXPECT_EQ(m->nhfield, 1);
  mjData* d = mj_makeData(m);
  for (int i = 0; i < 2000; ++i) mj_step(m, d);
  double spread = 0;
  for (const auto& o : layout.occluders) {
    const int body = mj_name2id(m, mjOBJ_BODY, o.name.c_str());
    ASSERT_GE(body, 0);
    // However it tumbled, its lowest corner touches the ground and none is below it.
    const Eigen::Quaterniond q(d->xquat[4 * body], d->xquat[4 * body + 1], d->xquat[4 * body + 2],
                               d->xquat[4 * body + 3]);
    const Eigen::Vector3d centre(d->xpos[3 * body], d->xpos[3 * body + 1], d->xpos[3 * body + 2]);
    double clearance = INFINITY;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d corner =
          centre + q * Eigen::Vector3d((k & 1 ? 0.5 : -0.5) * o.size.x(), (k & 2 ? 0.5 : -0.5) * o.size.y(),
                                       (k & 4 ? 0.5 : -0.5) * o.size.z());
      clearance = std::min(clearance, corner.z() - layout.terrain.height(corner.x(), corner.y()));
    }
    EXPECT_NEAR(clearance, 0.0, 0.03) << o.name << " at " << centre.transpose();
    const double ground = layout.terrain.height(centre.x(), centre.y());
    spread = std::max(spread, std::abs(ground));
  }
  EXPECT_GT(spread, 0.5);  // the boxes landed at clearly different heights
  mj_deleteData(d);
  mj_deleteModel(m);
}

}  // namespace

namespace {

// Each pedestrian has a mocap proxy like the subject's, standing where the layout started it.
TEST(MjcfScene, PedestriansHaveKinematicProxies) {
  bml::scenes::SceneSpec s;
  s.clutter.count = 0;
  s.pedestrians.count = 2;
  const auto layout = bml::scenes::sample_layout(s, bml::sensors::SensorSpec{}, 3, 0);
  std::string error;
  mjModel* m = load(bml::scenes::scene_mjcf(layout), error);
  ASSERT_NE(m, nullptr) << error;
  EXPECT_EQ(m->nmocap, 3);
  for (const auto& w : layout.pedestrians) {
    const int id = mj_name2id(m, mjOBJ_BODY, (w.name + "_proxy").c_str());
    ASSERT_GE(id, 0) << w.name;
    EXPECT_GE(m->body_mocapid[id], 0);
    EXPECT_NEAR(m->body_pos[3 * id], w.world_from_body.translation().x(), 1e-6);
    EXPECT_NEAR(m->body_pos[3 * id + 1], w.world_from_body.translation().y(), 1e-6);
  }
  mj_deleteModel(m);
}

}  // namespace
