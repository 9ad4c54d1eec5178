#include "bml/capture_torch/mma.hpp"

#include <gtest/gtest.h>

#include "bml/capture/bezier_chain.hpp"
#include "bml/capture/synthetic_motion.hpp"
#include "bml/core/error.hpp"

namespace bml::capture_torch {
namespace {

using capture::Trajectory;

// TAD targets of `batch` synthetic windows: one (B, M_l, K, 9) double tensor per level.
std::vector<torch::Tensor> targets(const capture::LevelBuilder& builder, int batch) {
  capture::SyntheticMotionOptions options;
  options.frames = builder.schedule().frames;
  std::vector<std::vector<torch::Tensor>> items(static_cast<size_t>(builder.levels()));
  for (int b = 0; b < batch; ++b) {
    const auto packed = builder.targets(capture::synthetic_motion(options, 5, b));
    for (int l = 0; l < builder.levels(); ++l) {
      items[l].push_back(
          torch::from_blob(const_cast<double*>(packed[l].data()), {packed[l].rows(), 24, 9}, torch::kDouble)
              .clone());
    }
  }
  std::vector<torch::Tensor> out;
  for (auto& level : items) out.push_back(torch::stack(level));
  return out;
}

void zero_outputs(Mma& mma, size_t pairs) {
  torch::NoGradGuard no_grad;
  for (size_t i = 0; i < pairs; ++i) {
    auto last = mma->mlp(i)->ptr<torch::nn::LinearImpl>(2);
    last->weight.zero_();
    last->bias.zero_();
  }
}

// Positions of the coarsest chain sampled at every frame: (B, T, K, 3).
torch::Tensor coarse_curve(const capture::LevelBuilder& builder, const torch::Tensor& coarse) {
  std::vector<torch::Tensor> frames;
  for (int64_t b = 0; b < coarse.size(0); ++b) {
    const auto c = coarse[b].contiguous();
    const Eigen::Map<const Trajectory> packed(c.data_ptr<double>(), c.size(0), 24 * 9);
    const Trajectory curve =
        capture::sample_frames(capture::unpack_level(builder.knots(0), packed), builder.schedule().frames);
    frames.push_back(
        torch::from_blob(const_cast<double*>(curve.data()), {curve.rows(), 24, 3}, torch::kDouble).clone());
  }
  return torch::stack(frames);
}

TEST(Mma, ZeroMlpOnTheResampledBaseIsExactResampling) {
  const capture::LevelBuilder builder(capture::LevelSchedule{});
  const auto levels = targets(builder, 2);
  for (bool offsets : {false, true}) {
    MmaOptions o;
    o.hidden = 32;
    o.residual = MmaResidual::kResampled;
    o.handles_as_offsets = offsets;
    Mma mma(builder, o);
    mma->to(torch::kDouble);
    zero_outputs(mma, 2);
    std::vector<torch::Tensor> in = levels;
    if (offsets) {
      for (auto& x : in) x = points_to_offsets(x);
    }
    // Garbage finer predictions: with a zero MLP they must not matter.
    in[1] = in[1] + 10.0;
    in[2] = in[2] - 7.0;
    const auto out = mma->forward(in);
    ASSERT_EQ(out.joints.sizes(), (std::vector<int64_t>{2, 32, 24, 3}));
    EXPECT_LT((out.joints - coarse_curve(builder, levels[0])).abs().max().item<double>(), 1e-12) << offsets;
    // The refined finest level is the exact subdivision of the coarse chain, in the input's form.
    Resample r01(builder.knots(0), builder.knots(1), torch::kDouble);
    Resample r12(builder.knots(1), builder.knots(2), torch::kDouble);
    auto want = r12->forward(r01->forward(levels[0]));
    if (offsets) want = points_to_offsets(want);
    EXPECT_LT((out.refined[2] - want).abs().max().item<double>(), 1e-12) << offsets;
  }
}

TEST(Mma, ZeroMlpOnThePredictionBaseKeepsThePredictions) {
  const capture::LevelBuilder builder(capture::LevelSchedule{});
  const auto levels = targets(builder, 2);
  MmaOptions o;
  o.hidden = 32;
  Mma mma(builder, o);
  mma->to(torch::kDouble);
  zero_outputs(mma, 2);
  const auto out = mma->forward(levels);
  for (size_t l = 0; l < 3; ++l) EXPECT_TRUE(torch::equal(out.refined[l], levels[l])) << l;
  Resample r01(builder.knots(0), builder.knots(1), torch::kDouble);
  EXPECT_LT((out.resampled[0] - r01->forward(levels[0])).abs().max().item<double>(), 1e-12);
  EXPECT_TRUE(torch::equal(out.joints, levels[2].narrow(-1, 0, 3)));
  EXPECT_THROW(mma->forward({levels[0], levels[1]}), InputError);
  capture::LevelSchedule no_fine;
  no_fine.strides = {4, 2};
  EXPECT_THROW(Mma(capture::LevelBuilder(no_fine), o), InputError);
}

TEST(Mma, GradientsPassAFiniteDifferenceCheck) {
  capture::LevelSchedule s;
  s.frames = 8;
  s.strides = {4, 2, 1};
  const capture::LevelBuilder builder(s);
  for (bool offsets : {false, true}) {
    torch::manual_seed(7);
    MmaOptions o;
    o.joints = 2;
    o.hidden = 8;
    o.handles_as_offsets = offsets;
    Mma mma(builder, o);
    mma->to(torch::kDouble);
    std::vector<torch::Tensor> in;
    for (int64_t m : {2, 4, 8}) in.push_back(torch::randn({1, m, 2, 9}, torch::kDouble).requires_grad_(true));
    const auto weights = torch::randn({1, 8, 2, 3}, torch::kDouble);
    auto loss_of = [&](const std::vector<torch::Tensor>& x) {
      return (torch::tanh(mma->forward(x).joints) * weights).sum();
    };
    loss_of(in).backward();
    double worst = 0.0;
    for (size_t l = 0; l < in.size(); ++l) {
      const auto grad = in[l].grad().reshape({-1});
      EXPECT_GT(grad.abs().sum().item<double>(), 0.0) << "level " << l;  // coarse levels reach Ĵ too
      for (int64_t i = 0; i < grad.numel(); i += 5) {
        torch::NoGradGuard no_grad;
        std::vector<torch::Tensor> plus, minus;
        for (const auto& x : in) {
          plus.push_back(x.detach().clone());
          minus.push_back(x.detach().clone());
        }
        plus[l].view({-1})[i] += 1e-6;
        minus[l].view({-1})[i] -= 1e-6;
        const double fd = (loss_of(plus) - loss_of(minus)).item<double>() / 2e-6;
        worst = std::max(worst, std::abs(fd - grad[i].item<double>()));
      }
    }
    EXPECT_LT(worst, 1e-7) << offsets;
  }
}

}  // namespace
}  // namespace bml::capture_torch
