#include "bml/capture_torch/point_ops.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "bml/core/error.hpp"

namespace bml::capture_torch {
namespace {

// Brute force FPS: recompute every candidate's distance to the whole selected set each step.
std::vector<int64_t> fps_reference(const torch::Tensor& cloud, int64_t npoint, bool skip) {
  const auto p = cloud.contiguous();
  const float* x = p.data_ptr<float>();
  const int64_t n = p.size(0);
  std::vector<int64_t> sel{0};
  while (static_cast<int64_t>(sel.size()) < npoint) {
    int64_t best_i = 0;
    float best = -1.0f;
    for (int64_t k = 0; k < n; ++k) {
      const float* q = x + 3 * k;
      if (skip && q[0] * q[0] + q[1] * q[1] + q[2] * q[2] <= 1e-3f) continue;
      float d = 1e10f;
      for (int64_t s : sel) {
        const float dx = q[0] - x[3 * s], dy = q[1] - x[3 * s + 1], dz = q[2] - x[3 * s + 2];
        d = std::min(d, dx * dx + dy * dy + dz * dz);
      }
      if (d > best) {
        best = d;
        best_i = k;
      }
    }
    sel.push_back(best_i);
  }
  return sel;
}

// Brute force ball query: every hit in index order, the first nsample kept, padded with the first.
std::vector<int64_t> ball_reference(const torch::Tensor& cloud, const float* c, float r, int64_t nsample) {
  const auto p = cloud.contiguous();
  const float* x = p.data_ptr<float>();
  std::vector<int64_t> hits;
  for (int64_t k = 0; k < p.size(0); ++k) {
    const float dx = c[0] - x[3 * k], dy = c[1] - x[3 * k + 1], dz = c[2] - x[3 * k + 2];
    if (dx * dx + dy * dy + dz * dz < r * r) hits.push_back(k);
  }
  std::vector<int64_t> out(static_cast<size_t>(nsample), hits.empty() ? 0 : hits.front());
  for (size_t i = 0; i < hits.size() && i < out.size(); ++i) out[i] = hits[i];
  return out;
}

std::vector<int64_t> row(const torch::Tensor& t) {
  const auto c = t.contiguous();
  return std::vector<int64_t>(c.data_ptr<int64_t>(), c.data_ptr<int64_t>() + c.numel());
}

// Random clouds with a few points pushed next to the origin (inside the skip radius).
torch::Tensor random_clouds(int64_t b, int64_t n, uint64_t seed) {
  torch::manual_seed(seed);
  auto x = torch::rand({b, n, 3}) * 2.0 - 1.0;
  x.narrow(1, 5, 4).mul_(0.01);
  return x;
}

TEST(PointOps, FarthestPointSamplingMatchesBruteForce) {
  at::set_num_threads(2);
  const auto clouds = random_clouds(4, 300, 1);
  for (bool skip : {true, false}) {
    const auto got = farthest_point_sample(clouds, 64, skip);
    ASSERT_EQ(got.sizes(), (std::vector<int64_t>{4, 64}));
    for (int64_t b = 0; b < 4; ++b) EXPECT_EQ(row(got[b]), fps_reference(clouds[b], 64, skip)) << b;
  }
}

TEST(PointOps, FpsSkipQuirkNeverPicksPointsNearTheOriginAfterTheFirst) {
  // Index 0 and 3 sit inside the 1e-3 squared radius, the others are far apart.
  auto cloud = torch::tensor({0.01f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.02f, 0.0f, -1.0f,
                              0.0f, 0.0f, 0.0f, 0.0f, 1.0f})
                   .view({1, 6, 3});
  const auto with_skip = row(farthest_point_sample(cloud, 6, true)[0]);
  EXPECT_EQ(with_skip[0], 0);
  for (size_t j = 1; j < with_skip.size(); ++j) {
    EXPECT_NE(with_skip[j], 0);
    EXPECT_NE(with_skip[j], 3);
  }
  // Without the skip every point of a distinct cloud is taken once.
  auto without = row(farthest_point_sample(cloud, 6, false)[0]);
  std::sort(without.begin(), without.end());
  EXPECT_EQ(without, (std::vector<int64_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(row(farthest_point_sample_tensor(cloud, 6, true)[0]), with_skip);
}

TEST(PointOps, BallQueryMatchesBruteForceIncludingShortBalls) {
  at::set_num_threads(2);
  const auto clouds = random_clouds(3, 400, 2);
  const auto centers = gather_points(clouds, farthest_point_sample(clouds, 50, true));
  for (double r : {0.05, 0.2, 0.6}) {
    const auto got = ball_query(clouds, centers, r, 16);
    ASSERT_EQ(got.sizes(), (std::vector<int64_t>{3, 50, 16}));
    int short_balls = 0;
    for (int64_t b = 0; b < 3; ++b) {
      const auto c = centers[b].contiguous();
      for (int64_t s = 0; s < 50; ++s) {
        const auto want = ball_reference(clouds[b], c.data_ptr<float>() + 3 * s, static_cast<float>(r), 16);
        ASSERT_EQ(row(got[b][s]), want) << "r " << r << " b " << b << " s " << s;
        short_balls += want.back() == want.front();
      }
    }
    if (r == 0.05) {
      EXPECT_GT(short_balls, 100);  // most balls are short and repeat the first hit
    }
  }
}

TEST(PointOps, BallQueryIsStrictAndEmptyBallsAreZero) {
  // Point 1 lies exactly on the sphere of radius 0.5 (0.25 == r^2 in float): excluded.
  auto cloud = torch::tensor({3.0f, 0.0f, 0.0f, 0.5f, 0.0f, 0.0f, 0.25f, 0.0f, 0.0f}).view({1, 3, 3});
  auto center = torch::zeros({1, 2, 3});
  center[0][1][0] = -5.0f;  // nothing near
  const auto got = ball_query(cloud, center, 0.5, 4);
  EXPECT_EQ(row(got[0][0]), (std::vector<int64_t>{2, 2, 2, 2}));
  EXPECT_EQ(row(got[0][1]), (std::vector<int64_t>{0, 0, 0, 0}));
  EXPECT_TRUE(torch::equal(got, ball_query_tensor(cloud, center, 0.5, 4)));
}

TEST(PointOps, TensorPathEqualsTheLoopPath) {
  at::set_num_threads(2);
  for (uint64_t seed : {3, 4}) {
    const auto clouds = random_clouds(3, 257, seed);
    for (bool skip : {true, false}) {
      const auto a = farthest_point_sample_loop(clouds, 97, skip);
      EXPECT_TRUE(torch::equal(a, farthest_point_sample_tensor(clouds, 97, skip)));
    }
    const auto centers = gather_points(clouds, farthest_point_sample(clouds, 40, true));
    for (double r : {0.1, 0.3}) {
      for (int64_t k : {8, 32, 300}) {
        EXPECT_TRUE(
            torch::equal(ball_query_loop(clouds, centers, r, k), ball_query_tensor(clouds, centers, r, k)))
            << r << " " << k;
      }
    }
  }
  // Double clouds go through the same dispatch.
  const auto d = random_clouds(2, 100, 5).to(torch::kDouble);
  EXPECT_TRUE(
      torch::equal(farthest_point_sample_loop(d, 30, true), farthest_point_sample_tensor(d, 30, true)));
}

TEST(PointOps, GathersIndexAndPassGradients) {
  torch::manual_seed(6);
  auto values = torch::randn({2, 5, 4}, torch::requires_grad());
  const auto idx = torch::tensor({0, 4, 4, 1, 2, 2, 2, 3}, torch::kLong).view({2, 4});
  const auto g = gather_points(values, idx);
  for (int64_t b = 0; b < 2; ++b) {
    for (int64_t s = 0; s < 4; ++s) EXPECT_TRUE(torch::equal(g[b][s], values[b][idx[b][s].item<int64_t>()]));
  }
  const auto grouped = group_points(values, idx.view({2, 2, 2}));
  EXPECT_EQ(grouped.sizes(), (std::vector<int64_t>{2, 2, 2, 4}));
  EXPECT_TRUE(torch::equal(grouped.reshape({2, 4, 4}), g));
  grouped.sum().backward();
  // Each source row's gradient counts how often it was picked.
  const auto counts = torch::tensor({1, 1, 0, 0, 2, 0, 0, 3, 1, 0}, torch::kFloat).view({2, 5, 1});
  EXPECT_TRUE(torch::equal(values.grad(), counts.expand({2, 5, 4})));
  EXPECT_THROW(farthest_point_sample(torch::zeros({1, 4, 3}), 5), InputError);
  EXPECT_THROW(ball_query(torch::zeros({1, 4, 2}), torch::zeros({1, 1, 3}), 0.1, 2), InputError);
}

}  // namespace
}  // namespace bml::capture_torch
