#include "bml/eval/pipeline.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "bml/core/error.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace fs = std::filesystem;

TEST(Pipeline, UnknownStageIsRefusedBeforeAnythingIsWritten) {
  const auto dir = bml::test::scratch_dir();
  std::ofstream(dir / "c.yaml") << "run:\n  stages: [teleport]\n";
  bml::eval::RunOptions o;
  o.config_file = dir / "c.yaml";
  o.out = (dir / "out").string();
  try {
    bml::eval::run_pipeline(o);
    FAIL();
  } catch (const bml::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown stage 'teleport'"), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(Pipeline, SameConfigAndSeedGiveSameBytes) {
  const auto dir = bml::test::scratch_dir();
  std::ofstream(dir / "c.yaml")
      << "run:\n  seed: 5\n  stages: [representation_study]\nmotion:\n  clips: 2\n  frames: 64\n";
  bml::eval::RunOptions o;
  o.config_file = dir / "c.yaml";
  o.out = (dir / "a").string();
  bml::eval::run_pipeline(o);
  o.out = (dir / "b").string();
  bml::eval::run_pipeline(o);
  const auto a = bml::Manifest::read(dir / "a"), b = bml::Manifest::read(dir / "b");
  ASSERT_EQ(a.files.size(), b.files.size());
  for (size_t i = 0; i < a.files.size(); ++i)
    EXPECT_EQ(a.files[i].sha256, b.files[i].sha256) << a.files[i].path;
}

TEST(Pipeline, BvhMotionFromSharedData) {
  BML_REQUIRE_SHARED(bvh, "mocap/cmu/16_27.bvh");
  const auto dir = bml::test::scratch_dir();
  std::ofstream(dir / "c.yaml") << "run:\n  stages: [representation_study]\nmotion:\n  source: bvh\n  file: "
                                << bvh.string() << "\n  fps: 30\n";
  bml::eval::RunOptions o;
  o.config_file = dir / "c.yaml";
  o.out = (dir / "out").string();
  bml::eval::run_pipeline(o);
  EXPECT_TRUE(fs::exists(dir / "out" / "representation_study.md"));
}
