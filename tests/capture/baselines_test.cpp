#include "bml/capture_torch/baselines.hpp"

#include <gtest/gtest.h>
#include <torch/torch.h>

namespace bml::capture_torch {
namespace {

RecurrentCaptureConfig small(RecurrentCaptureConfig c) {
  c.frames = 8;
  c.num_points = 64;
  for (auto& s : c.pointnet2.stages)
    if (!s.group_all) s.npoint = std::min<int64_t>(s.npoint, 32);
  return c;
}

TEST(RecurrentCapture, LidarcapAndLivehpsGiveJointsAndRotationsWithoutLevels) {
  torch::manual_seed(3);
  for (const auto& cfg :
       {small(RecurrentCaptureConfig::lidarcap("tiny")), small(RecurrentCaptureConfig::livehps("tiny"))}) {
    RecurrentCapture m(cfg);
    m->eval();
    const auto out = m->forward(torch::randn({2, 8, 64, 3}) * 0.3);
    EXPECT_EQ(out.joints.sizes(), (std::vector<int64_t>{2, 8, 24, 3}));
    EXPECT_EQ(out.rotmats.sizes(), (std::vector<int64_t>{2, 8, 24, 3, 3}));
    EXPECT_TRUE(out.levels.empty());
    // Rotations are proper: R R^T = I, det R = 1.
    const auto r = out.rotmats.reshape({-1, 3, 3});
    EXPECT_LT((r.matmul(r.transpose(1, 2)) - torch::eye(3)).abs().max().item<double>(), 1e-4);
    EXPECT_LT((torch::det(r) - 1).abs().max().item<double>(), 1e-4);
    EXPECT_EQ(m->encoder().is_empty(), cfg.encoder == FrameEncoder::kPointNet);
  }
}

TEST(RecurrentCapture, TheBidirectionalGruLetsTheLastFrameReachTheFirst) {
  torch::manual_seed(4);
  RecurrentCapture m(small(RecurrentCaptureConfig::livehps("tiny")));
  m->eval();
  torch::NoGradGuard g;
  auto points = torch::randn({1, 8, 64, 3}) * 0.3;
  const auto a = m->forward(points).joints;
  points[0][7] += 0.5;
  const auto b = m->forward(points).joints;
  EXPECT_GT((a[0][0] - b[0][0]).abs().max().item<double>(), 1e-6);
}

TEST(RecurrentCapture, FitsAFixedBatch) {
  torch::manual_seed(5);
  RecurrentCapture m(small(RecurrentCaptureConfig::livehps("tiny")));
  const auto points = torch::randn({2, 8, 64, 3}) * 0.3;
  const auto target = torch::randn({2, 8, 24, 3}) * 0.2;
  torch::optim::Adam opt(m->parameters(), torch::optim::AdamOptions(3e-3));
  double first = 0, last = 0;
  for (int step = 0; step < 60; ++step) {
    const auto loss = (m->forward(points).joints - target).pow(2).mean();
    if (step == 0) first = loss.item<double>();
    last = loss.item<double>();
    opt.zero_grad();
    loss.backward();
    opt.step();
  }
  EXPECT_LT(last, 0.3 * first);
}

}  // namespace
}  // namespace bml::capture_torch
