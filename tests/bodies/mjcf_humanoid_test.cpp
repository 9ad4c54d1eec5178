// The generated MJCF must be accepted by MuJoCo itself (linked into this test only).
#include "bml/bodies/mjcf_humanoid.hpp"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <fstream>

#include "bml/bodies/shape_space.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace bml::bodies {
namespace {

struct Loaded {
  mjModel* model = nullptr;
  ~Loaded() {
    if (model) mj_deleteModel(model);
  }
};

void load(const std::string& xml, Loaded& out) {
  const auto path = test::scratch_dir() / "humanoid.xml";
  std::ofstream(path) << xml;
  char error[1000] = "";
  out.model = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  ASSERT_NE(out.model, nullptr) << error;
}

double total_mass(const mjModel* m) {
  double mass = 0;
  for (int b = 0; b < m->nbody; ++b) mass += m->body_mass[b];
  return mass;
}

TEST(MjcfHumanoid, MujocoLoadsItWithOneBodyPerJointAndAdultMass) {
  const auto body = open_body();
  Loaded l;
  load(mjcf_humanoid(*body, Eigen::VectorXd::Zero(kNumBetas)), l);
  EXPECT_EQ(l.model->nbody, kNumJoints + 1);
  EXPECT_EQ(l.model->njnt, kNumJoints);  // free root + 23 balls
  EXPECT_EQ(l.model->nq, 7 + 4 * (kNumJoints - 1));
  for (int k = 0; k < kNumJoints; ++k)
    EXPECT_GE(mj_name2id(l.model, mjOBJ_BODY, std::string(kJointNames[size_t(k)]).c_str()), 0);
  EXPECT_GT(total_mass(l.model), 50.0);
  EXPECT_LT(total_mass(l.model), 90.0);
}

TEST(MjcfHumanoid, HeavierShapesWeighMore) {
  const auto body = open_body();
  Eigen::VectorXd heavy = Eigen::VectorXd::Zero(kNumBetas);
  heavy[1] = 2.0;
  heavy[0] = 1.0;
  Loaded a, b;
  load(mjcf_humanoid(*body, Eigen::VectorXd::Zero(kNumBetas)), a);
  load(mjcf_humanoid(*body, heavy), b);
  EXPECT_GT(total_mass(b.model), 1.2 * total_mass(a.model));
}

TEST(MjcfHumanoid, HingeVariantSimulatesAndStaysOnTheFloor) {
  const auto body = open_body();
  MjcfOptions opt;
  opt.ball_joints = false;
  Loaded l;
  load(mjcf_humanoid(*body, Eigen::VectorXd::Zero(kNumBetas), opt), l);
  EXPECT_EQ(l.model->njnt, 1 + 3 * (kNumJoints - 1));
  mjData* d = mj_makeData(l.model);
  for (int i = 0; i < 500; ++i) mj_step(l.model, d);
  for (int i = 0; i < l.model->nq; ++i) ASSERT_TRUE(std::isfinite(d->qpos[i]));
  // The root (pelvis) settles on the floor: above it, below its start height.
  EXPECT_GT(d->qpos[2], 0.05);
  EXPECT_LT(d->qpos[2], 1.2);
  mj_deleteData(d);
}

TEST(MjcfHumanoid, RefusesANonsenseDensity) {
  MjcfOptions opt;
  opt.density = -1;
  EXPECT_THROW(mjcf_humanoid(*open_body(), Eigen::VectorXd::Zero(kNumBetas), opt), std::exception);
}

}  // namespace
}  // namespace bml::bodies
