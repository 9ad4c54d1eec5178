#include "bml/capture/point_sampling.hpp"

#include <gtest/gtest.h>

#include <set>

namespace bml::capture {
namespace {

Points random_cloud(int n, uint64_t index) {
  Stream s(5, index, "test/cloud");
  Points p(n, 3);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) p(i, c) = static_cast<float>(s.uniform(-1.0, 1.0));
  return p;
}

// Brute force: each step recomputes every point's distance to the whole chosen set.
std::vector<int> reference_fps(const Points& p, int count) {
  std::vector<int> chosen = {0};
  while (static_cast<int>(chosen.size()) < std::min<int>(count, static_cast<int>(p.rows()))) {
    int best = -1;
    float best_d = -1;
    for (int k = 0; k < p.rows(); ++k) {
      float d = 1e10f;
      for (int c : chosen) d = std::min(d, (p.row(k) - p.row(c)).squaredNorm());
      if (d > best_d) {
        best_d = d;
        best = k;
      }
    }
    chosen.push_back(best);
  }
  return chosen;
}

TEST(PointSampling, FarthestPointPicksMatchBruteForce) {
  const Points p = random_cloud(300, 0);
  const std::vector<int> fps = farthest_point_indices(p, 64);
  EXPECT_EQ(fps, reference_fps(p, 64));
  EXPECT_EQ(fps.front(), 0);
  EXPECT_EQ(std::set<int>(fps.begin(), fps.end()).size(), 64u);
}

TEST(PointSampling, ExactlyNPointsForEveryInputSize) {
  SamplingOptions o;
  o.points = 512;
  for (SamplingMethod m : {SamplingMethod::kFarthest, SamplingMethod::kRandom}) {
    o.method = m;
    for (int n : {1, 7, 511, 512, 513, 2000}) {
      const Points p = random_cloud(n, static_cast<uint64_t>(n));
      Stream s(1, 2, "test/sample");
      const SampledPoints out = sample_points(p, o, s);
      ASSERT_EQ(out.points.rows(), 512);
      ASSERT_EQ(out.indices.size(), 512u);
      EXPECT_FALSE(out.empty);
      for (int i = 0; i < 512; ++i) {
        ASSERT_GE(out.indices[i], 0);
        ASSERT_LT(out.indices[i], n);
        EXPECT_EQ(out.points.row(i), p.row(out.indices[i]));
      }
      // FPS with enough points takes distinct ones; with too few it takes all, then repeats.
      if (m == SamplingMethod::kFarthest) {
        const std::set<int> distinct(out.indices.begin(), out.indices.end());
        EXPECT_EQ(distinct.size(), static_cast<size_t>(std::min(n, 512)));
        if (n < 512) {
          EXPECT_EQ(out.indices[n], out.indices[0]);
        }
      }
    }
  }
}

TEST(PointSampling, EmptyFrameGivesZerosAndFlag) {
  SamplingOptions o;
  o.points = 16;
  Stream s(1, 2, "test/sample");
  const SampledPoints out = sample_points(Points(0, 3), o, s);
  EXPECT_TRUE(out.empty);
  EXPECT_EQ(out.points.rows(), 16);
  EXPECT_EQ(out.points.cwiseAbs().maxCoeff(), 0.0f);
  EXPECT_TRUE(out.indices.empty());
}

TEST(PointSampling, RandomDrawsArePureFunctionsOfTheStream) {
  SamplingOptions o;
  o.points = 128;
  o.method = SamplingMethod::kRandom;
  const Points p = random_cloud(1000, 3);
  Stream a(9, 4, "capture/points"), b(9, 4, "capture/points"), c(9, 5, "capture/points");
  const SampledPoints x = sample_points(p, o, a), y = sample_points(p, o, b), z = sample_points(p, o, c);
  EXPECT_EQ(x.indices, y.indices);
  EXPECT_NE(x.indices, z.indices);
  // With replacement: 128 draws of 1000 almost surely repeat nothing, but all indices are in range.
  std::set<int> distinct(x.indices.begin(), x.indices.end());
  EXPECT_GT(distinct.size(), 100u);
}

TEST(PointSampling, SkipNearOriginNeverPicksPointsAtTheOrigin) {
  Points p = random_cloud(50, 7);
  p.row(10).setZero();
  p.row(20) << 0.01f, 0.01f, 0.0f;
  const std::vector<int> all = farthest_point_indices(p, 50, true);
  EXPECT_EQ(all.size(), 48u);
  for (int i : all) {
    EXPECT_NE(i, 10);
    EXPECT_NE(i, 20);
  }
  EXPECT_EQ(farthest_point_indices(p, 50, false).size(), 50u);
}

TEST(PointSampling, DuplicatePointsStopFpsThenRepeat) {
  Points p(4, 3);
  p << 0, 0, 0, 1, 0, 0, 1, 0, 0, 0, 0, 0;
  EXPECT_EQ(farthest_point_indices(p, 4), (std::vector<int>{0, 1}));
  SamplingOptions o;
  o.points = 5;
  Stream s(1, 1, "x");
  EXPECT_EQ(sample_points(p, o, s).indices, (std::vector<int>{0, 1, 0, 1, 0}));
}

}  // namespace
}  // namespace bml::capture
