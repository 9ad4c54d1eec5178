#include "bml/capture_torch/resample_torch.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "bml/capture/levels.hpp"
#include "bml/capture/resample.hpp"
#include "bml/capture/synthetic_motion.hpp"

namespace bml::capture_torch {
namespace {

using capture::Trajectory;

// Levels of `batch` windows as a (B, M, K, 9) double tensor.
torch::Tensor level_tensor(const capture::LevelBuilder& builder, int level, int batch) {
  capture::SyntheticMotionOptions options;
  options.frames = builder.schedule().frames;
  std::vector<torch::Tensor> items;
  for (int b = 0; b < batch; ++b) {
    Trajectory packed = builder.targets(capture::synthetic_motion(options, 9, b))[level];
    items.push_back(torch::from_blob(packed.data(), {packed.rows(), 24, 9}, torch::kDouble).clone());
  }
  return torch::stack(items);
}

TEST(ResampleTorch, MatchesTheEigenMapAndReproducesNestedCurves) {
  const capture::LevelBuilder builder(capture::LevelSchedule{});
  const torch::Tensor coarse = level_tensor(builder, 0, 3);
  Resample resample(builder.knots(0), builder.knots(1), torch::kDouble);
  const torch::Tensor fine = resample->forward(coarse);
  ASSERT_EQ(fine.sizes(), (std::vector<int64_t>{3, 16, 24, 9}));
  for (int b = 0; b < 3; ++b) {
    Trajectory packed(8, 24 * 9);
    std::memcpy(packed.data(), coarse[b].contiguous().data_ptr<double>(), sizeof(double) * packed.size());
    const capture::BezierChain chain = capture::unpack_level(builder.knots(0), packed);
    const capture::BezierChain want = capture::resample(chain, builder.resample_to_next(0), builder.knots(1));
    const Trajectory want_packed = capture::pack_level(want);
    const torch::Tensor got = fine[b].contiguous();
    const Eigen::Map<const Trajectory> got_map(got.data_ptr<double>(), 16, 24 * 9);
    EXPECT_LT((got_map - want_packed).cwiseAbs().maxCoeff(), 1e-12);
    // Same curve as the coarse level at every frame.
    const Trajectory a = capture::sample_frames(chain, 32);
    const Trajectory c = capture::sample_frames(capture::unpack_level(builder.knots(1), got_map), 32);
    EXPECT_LT((a - c).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(ResampleTorch, FloatByDefaultAndOffsetsRoundTrip) {
  const capture::LevelBuilder builder(capture::LevelSchedule{});
  Resample resample(builder.knots(1), builder.knots(2));
  EXPECT_EQ(resample->matrix().scalar_type(), torch::kFloat);
  const torch::Tensor x = level_tensor(builder, 1, 2).to(torch::kFloat);
  EXPECT_EQ(resample->forward(x).scalar_type(), torch::kFloat);
  EXPECT_TRUE(torch::allclose(offsets_to_points(points_to_offsets(x)), x, 1e-6, 1e-6));
  EXPECT_THROW(resample->forward(x.narrow(1, 0, 5)), std::invalid_argument);
}

TEST(ResampleTorch, GradientsPassAFiniteDifferenceCheck) {
  const capture::LevelBuilder builder(capture::LevelSchedule{});
  Resample resample(builder.knots(0), builder.knots(1), torch::kDouble);
  torch::manual_seed(0);
  torch::Tensor x = torch::randn({2, 8, 3, 9}, torch::kDouble).requires_grad_(true);
  const torch::Tensor weights = torch::randn({2, 16, 3, 9}, torch::kDouble);
  // A non-linear scalar loss so the check covers more than a constant Jacobian.
  auto loss_of = [&](const torch::Tensor& in) {
    return (torch::tanh(resample->forward(in)) * weights).sum();
  };
  loss_of(x).backward();
  const torch::Tensor grad = x.grad().clone();
  torch::NoGradGuard no_grad;
  const double eps = 1e-6;
  torch::Tensor flat = x.detach().clone().reshape({-1});
  double worst = 0.0;
  for (int64_t i = 0; i < flat.numel(); i += 7) {
    torch::Tensor plus = flat.clone(), minus = flat.clone();
    plus[i] += eps;
    minus[i] -= eps;
    const double fd =
        (loss_of(plus.reshape(x.sizes())).item<double>() - loss_of(minus.reshape(x.sizes())).item<double>()) /
        (2 * eps);
    worst = std::max(worst, std::abs(fd - grad.reshape({-1})[i].item<double>()));
  }
  EXPECT_LT(worst, 1e-7);
  EXPECT_GT(grad.abs().sum().item<double>(), 0.0);
}

}  // namespace
}  // namespace bml::capture_torch
