#include "bml/eval/evaluate.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "bml/core/error.hpp"
#include "bml/core/npy.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace {

void write_joints(const std::filesystem::path& file, int frames, double offset) {
  std::vector<double> j(static_cast<size_t>(frames) * 72);
  for (size_t i = 0; i < j.size(); ++i) j[i] = 0.01 * static_cast<double>(i % 72);
  for (int t = 0; t < frames; ++t) j[static_cast<size_t>(t) * 72 + 3 * 4] += offset;  // left knee x
  bml::npy::save_npz(file, {{"joints", bml::npy::Array::from_double({size_t(frames), 24, 3}, j)},
                            {"fps", bml::npy::Array::from_double({}, {10.0})}});
}

TEST(Evaluate, ScoresNpzFilesAndWritesJson) {
  const auto dir = bml::test::scratch_dir();
  write_joints(dir / "gt.npz", 20, 0.0);
  write_joints(dir / "pred.npz", 20, 0.024);
  bml::eval::MetricOptions o;
  o.bootstrap_samples = 100;
  const auto r = bml::eval::evaluate_npz(dir / "pred.npz", dir / "gt.npz", o);
  EXPECT_NEAR(r.mpjpe_mm, 1.0, 1e-9);  // 24 mm on one joint of 24
  const auto j = nlohmann::json::parse(bml::eval::metrics_json(r, o));
  EXPECT_NEAR(j["mpjpe_mm"].get<double>(), 1.0, 1e-9);
  EXPECT_EQ(j["switches"]["root_align"], "joint0");
  EXPECT_EQ(j["per_joint_mm"].size(), 24u);
}

TEST(Evaluate, RefusesMismatchedOrMalformedFiles) {
  const auto dir = bml::test::scratch_dir();
  write_joints(dir / "a.npz", 20, 0.0);
  write_joints(dir / "b.npz", 19, 0.0);
  bml::eval::MetricOptions o;
  EXPECT_THROW(bml::eval::evaluate_npz(dir / "a.npz", dir / "b.npz", o), bml::InputError);
  bml::npy::save_npz(dir / "c.npz",
                     {{"joints", bml::npy::Array::from_double({2, 23, 3}, std::vector<double>(138))}});
  EXPECT_THROW(bml::eval::load_npz_joints(dir / "c.npz"), bml::InputError);
  bml::npy::save_npz(dir / "d.npz",
                     {{"poses", bml::npy::Array::from_double({1, 72}, std::vector<double>(72))}});
  try {
    bml::eval::load_npz_joints(dir / "d.npz");
    FAIL();
  } catch (const bml::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("joints"), std::string::npos);
  }
}

}  // namespace
