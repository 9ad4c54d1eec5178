#include "bml/capture_torch/pointnet2.hpp"

#include <gtest/gtest.h>

#include "bml/core/error.hpp"

namespace bml::capture_torch {
namespace {

// A smaller encoder for the gradient and ordering checks.
PointNet2Options small_options() {
  PointNet2Options o;
  o.stages = {
      {32, 0.3, 32, {32, 32, 64}, false}, {16, 0.6, 32, {64, 64, 128}, false}, {0, 0.0, 0, {128, 256}, true}};
  return o;
}

TEST(PointNet2, LidarcapEncoderShapes) {
  at::set_num_threads(2);
  torch::manual_seed(0);
  PointNet2Encoder encoder;
  ASSERT_EQ(encoder->options().feature_dim(), 1024);
  torch::NoGradGuard no_grad;
  const auto out = encoder->forward(torch::rand({2, 512, 3}) - 0.5);
  EXPECT_EQ(out.sizes(), (std::vector<int64_t>{2, 1024}));
  EXPECT_TRUE(torch::isfinite(out).all().item<bool>());
  const auto levels = encoder->forward_levels(torch::rand({1, 512, 3}));
  ASSERT_EQ(levels.size(), 4u);
  EXPECT_EQ(levels[1].features.sizes(), (std::vector<int64_t>{1, 256, 128}));
  EXPECT_EQ(levels[2].features.sizes(), (std::vector<int64_t>{1, 128, 256}));
  EXPECT_EQ(levels[3].features.sizes(), (std::vector<int64_t>{1, 1, 1024}));
  EXPECT_THROW(encoder->forward(torch::rand({1, 100, 3})), InputError);  // fewer points than centroids
}

TEST(PointNet2, GradientsReachEveryParameterAndThePoints) {
  at::set_num_threads(2);
  torch::manual_seed(1);
  PointNet2Encoder encoder(small_options());
  auto points = (torch::rand({3, 96, 3}) - 0.5).requires_grad_(true);
  encoder->forward(points).pow(2).sum().backward();
  for (const auto& p : encoder->named_parameters()) {
    ASSERT_TRUE(p.value().grad().defined()) << p.key();
    EXPECT_GT(p.value().grad().abs().sum().item<double>(), 0.0) << p.key();
  }
  EXPECT_GT(points.grad().abs().sum().item<double>(), 0.0);
}

TEST(PointNet2, GlobalFeatureIsInvariantToPointOrderInEvalMode) {
  at::set_num_threads(2);
  torch::manual_seed(2);
  PointNet2Encoder encoder(small_options());
  // Train-mode passes give the batch norms non-trivial running statistics.
  for (int i = 0; i < 3; ++i) encoder->forward(torch::rand({4, 96, 3}) - 0.5);
  encoder->eval();
  torch::NoGradGuard no_grad;
  const auto points = torch::rand({2, 96, 3}) - 0.5;
  // FPS starts at index 0, so the permutation keeps point 0; with nsample >= every ball's
  // population the groups are whole balls and the max-pools see the same sets.
  auto perm = torch::cat({torch::zeros({1}, torch::kLong), 1 + torch::randperm(95, torch::kLong)});
  const auto a = encoder->forward(points);
  const auto b = encoder->forward(points.index_select(1, perm));
  EXPECT_TRUE(torch::allclose(a, b, 1e-5, 1e-6));
  // Moving the first point changes the centroids: the feature is not a plain set function.
  const auto rolled = encoder->forward(points.roll(1, 1));
  EXPECT_FALSE(torch::allclose(a, rolled, 1e-5, 1e-6));
}

TEST(PointNet2, InterpolationReproducesKnownPoints) {
  torch::manual_seed(3);
  const auto known = torch::rand({2, 10, 3});
  const auto feats = torch::randn({2, 10, 5});
  // At a known point the inverse-distance weights collapse onto that point.
  const auto at_known = interpolate_features(known.narrow(1, 0, 4), known, feats);
  EXPECT_TRUE(torch::allclose(at_known, feats.narrow(1, 0, 4), 1e-4, 1e-5));
  const auto one = interpolate_features(known, known.narrow(1, 0, 1), feats.narrow(1, 0, 1));
  EXPECT_TRUE(torch::equal(one, feats.narrow(1, 0, 1).expand({2, 10, 5})));
}

TEST(PointNet2, PretrainHeadShapesAndGradients) {
  at::set_num_threads(2);
  torch::manual_seed(4);
  PointNet2Pretrain model(PointNet2Encoder(small_options()),
                          PointNet2PretrainOptions{24, 24, {{128, 128}, {128, 64}, {64, 64}}, 128, 0.5});
  const auto points = torch::rand({2, 96, 3}) - 0.5;
  const auto out = model->forward(points);
  EXPECT_EQ(out.global.sizes(), (std::vector<int64_t>{2, 256}));
  EXPECT_EQ(out.part_logits.sizes(), (std::vector<int64_t>{2, 96, 24}));
  EXPECT_EQ(out.joints.sizes(), (std::vector<int64_t>{2, 24, 3}));
  const auto labels = torch::randint(0, 24, {2 * 96}, torch::kLong);
  auto loss = torch::nn::functional::cross_entropy(out.part_logits.reshape({-1, 24}), labels) +
              out.joints.pow(2).mean();
  loss.backward();
  for (const auto& p : model->named_parameters()) {
    ASSERT_TRUE(p.value().grad().defined()) << p.key();
  }
  EXPECT_THROW(
      PointNet2Pretrain(PointNet2Encoder(small_options()), PointNet2PretrainOptions{24, 24, {{8}}, 8, 0.0}),
      InputError);
}

}  // namespace
}  // namespace bml::capture_torch
