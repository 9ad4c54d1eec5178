#include "bml/scenes/mjcf_scene.hpp"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cstring>
#include <memory>

namespace {

mjModel* load(const std::string& xml, std::string& error) {
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  mj_makeEmptyFileVFS(vfs.get(), "s.xml", static_cast<int>(xml.size()));
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), "s.xml")], xml.data(), xml.size());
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

}  // namespace
