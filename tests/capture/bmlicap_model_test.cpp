#include "bml/capture_torch/bmlicap_model.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <memory>

#include "bml/bodies/body_model.hpp"
#include "bml/bodies_torch/torch_body.hpp"
#include "bml/capture/synthetic_motion.hpp"
#include "bml/capture_torch/loss.hpp"
#include "bml/core/error.hpp"

namespace bml::capture_torch {
namespace {

// The tiny preset on 8-frame windows of 64 points with a reduced PointNet++.
BmlicapConfig test_config() {
  auto c = BmlicapConfig::tiny();
  c.schedule.frames = 8;
  c.schedule.strides = {4, 2, 1};
  c.num_points = 64;
  c.pointnet.stages = {
      {32, 0.3, 16, {32, 32, 64}, false}, {16, 0.6, 16, {64, 64, 128}, false}, {0, 0.0, 0, {128, 256}, true}};
  return c;
}

struct Batch {
  torch::Tensor points;
  LossTargets targets;
};

// Synthetic windows: points scattered around the joints, TAD targets, random rotations.
Batch make_batch(const BmlicapModel& model, int batch) {
  const auto& levels = model->levels();
  const int t = levels.schedule().frames;
  capture::SyntheticMotionOptions options;
  options.frames = t;
  std::vector<torch::Tensor> joints;
  std::vector<std::vector<torch::Tensor>> per_level(static_cast<size_t>(levels.levels()));
  for (int b = 0; b < batch; ++b) {
    const capture::Trajectory motion = capture::synthetic_motion(options, 11, b);
    joints.push_back(
        torch::from_blob(const_cast<double*>(motion.data()), {t, 24, 3}, torch::kDouble).clone());
    const auto packed = levels.targets(motion);
    for (int l = 0; l < levels.levels(); ++l) {
      per_level[l].push_back(
          torch::from_blob(const_cast<double*>(packed[l].data()), {packed[l].rows(), 24, 9}, torch::kDouble)
              .clone());
    }
  }
  Batch out;
  const auto j = torch::stack(joints).to(torch::kFloat);
  const auto pick = torch::randint(0, 24, {batch, t, model->config().num_points}, torch::kLong);
  out.points = j.gather(2, pick.unsqueeze(-1).expand({-1, -1, -1, 3})) +
               0.05 * torch::randn({batch, t, model->config().num_points, 3});
  for (auto& level : per_level) out.targets.levels.push_back(torch::stack(level).to(torch::kFloat));
  out.targets.rotmats = bodies::axis_angle_to_rotmat(0.3 * torch::randn({batch, t, 24, 3}));
  return out;
}

std::shared_ptr<const bodies::TorchBody> body() {
  static const auto b = std::make_shared<const bodies::TorchBody>(*bodies::open_body());
  return b;
}

TEST(BmlicapModel, ForwardShapesAndGradientsEndToEnd) {
  at::set_num_threads(2);
  torch::manual_seed(0);
  BmlicapModel model(test_config());
  const auto batch = make_batch(model, 2);
  const auto out = model->forward(batch.points);
  ASSERT_EQ(out.levels.size(), 3u);
  EXPECT_EQ(out.levels[0].sizes(), (std::vector<int64_t>{2, 2, 24, 9}));
  EXPECT_EQ(out.levels[2].sizes(), (std::vector<int64_t>{2, 8, 24, 9}));
  EXPECT_EQ(out.joints.sizes(), (std::vector<int64_t>{2, 8, 24, 3}));
  EXPECT_EQ(out.rot6d.sizes(), (std::vector<int64_t>{2, 8, 24, 6}));
  EXPECT_EQ(out.rotmats.sizes(), (std::vector<int64_t>{2, 8, 24, 3, 3}));
  EXPECT_EQ(out.frame_features.sizes(), (std::vector<int64_t>{2, 8, 256}));
  const BmlicapLoss loss(body());
  const auto terms = loss(out, batch.targets);
  for (const auto& t : {terms.total, terms.motion, terms.theta, terms.fk}) {
    EXPECT_EQ(t.dim(), 0);
    EXPECT_GT(t.item<double>(), 0.0);
  }
  EXPECT_NEAR(terms.total.item<double>(),
              0.5 * terms.motion.item<double>() + terms.theta.item<double>() + terms.fk.item<double>(), 1e-3);
  terms.total.backward();
  for (const auto& p : model->named_parameters()) {
    ASSERT_TRUE(p.value().grad().defined()) << p.key();
    EXPECT_TRUE(torch::isfinite(p.value().grad()).all().item<bool>()) << p.key();
  }
  EXPECT_GT(model->encoder()->named_parameters()["sa1.mlp.layers.0.weight"].grad().abs().sum().item<double>(),
            0.0);
  EXPECT_THROW(model->forward(batch.points.narrow(1, 0, 7)), InputError);
}

TEST(BmlicapModel, LossDecreasesOnAFixedBatch) {
  at::set_num_threads(2);
  torch::manual_seed(1);
  BmlicapModel model(test_config());
  const auto batch = make_batch(model, 1);
  const BmlicapLoss loss(body());
  torch::optim::AdamW opt(model->parameters(), torch::optim::AdamWOptions(2e-3).weight_decay(1e-4));
  std::vector<double> totals, motions;
  for (int step = 0; step < 20; ++step) {
    opt.zero_grad();
    const auto terms = loss(model->forward(batch.points), batch.targets);
    terms.total.backward();
    opt.step();
    totals.push_back(terms.total.item<double>());
    motions.push_back(terms.motion.item<double>());
  }
  std::cout << "loss " << totals.front() << " -> " << totals.back() << " (L_M " << motions.front() << " -> "
            << motions.back() << ")\n";
  EXPECT_LT(totals.back(), 0.5 * totals.front());
  EXPECT_LT(motions.back(), 0.5 * motions.front());
}

TEST(BmlicapModel, IterativeRefinementStartsAsASinglePass) {
  at::set_num_threads(2);
  torch::manual_seed(2);
  auto c = test_config();
  c.refine_steps = 2;
  BmlicapModel model(c);
  const auto batch = make_batch(model, 1);
  model->eval();
  {
    torch::NoGradGuard no_grad;
    const auto out = model->forward(batch.points);
    ASSERT_EQ(out.step_joints.size(), 2u);
    // The feedback projection starts at zero, so the second pass repeats the first.
    EXPECT_TRUE(torch::equal(out.step_joints[0], out.step_joints[1]));
  }
  model->train();
  const BmlicapLoss loss(body());
  loss(model->forward(batch.points), batch.targets).total.backward();
  auto fb = model->named_parameters()["feedback.weight"];
  EXPECT_GT(fb.grad().abs().sum().item<double>(), 0.0);
  // Speed of one vs two passes on the same input (printed, not asserted).
  model->eval();
  torch::NoGradGuard no_grad;
  const auto features = model->encoder()->forward(batch.points.reshape({-1, 64, 3})).view({1, 8, -1});
  for (int steps : {1, 2}) {
    auto cs = c;
    cs.refine_steps = steps;
    BmlicapModel m(cs);
    m->eval();
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < 5; ++i) m->forward_features(features);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() / 5;
    std::cout << "refine_steps " << steps << ": " << ms << " ms per window after PointNet++\n";
  }
}

TEST(BmlicapModel, LossTermsFollowTheirDefinitions) {
  torch::manual_seed(4);
  const int64_t b = 2, t = 4;
  std::vector<torch::Tensor> target{torch::randn({b, 2, 24, 9}), torch::randn({b, 4, 24, 9})};
  auto pred = target;
  // Error of 1 in the first in-handle (channels 3..5) of anchor 0 and 0.5 in an anchor channel.
  pred[0] = pred[0].clone();
  pred[0].select(1, 0).narrow(-1, 3, 3).add_(1.0);
  pred[1] = pred[1].clone();
  pred[1][0][2][5][1].add_(0.5);
  // Per window: level 1 has b * 24 * 3 unit errors over M = 2, level 2 one 0.25 over M = 4.
  const double want = (b * 24 * 3 * 1.0 / 2 + 0.25 / 4) / b;
  EXPECT_NEAR(motion_loss(pred, target).item<double>(), want, 1e-5);
  EXPECT_NEAR(motion_loss(pred, target, true).item<double>(), 0.25 / 4 / b, 1e-6);  // end handle masked
  // As distances: each in-handle sqrt(3) off, the anchor 0.5.
  const double distances = (b * 24 * std::sqrt(3.0) / 2 + 0.5 / 4) / b;
  EXPECT_NEAR(motion_loss(pred, target, false, LossNorm::kEuclidean).item<double>(), distances, 1e-3);
  EXPECT_NEAR(motion_loss(pred, target, true, LossNorm::kEuclidean).item<double>(), 0.5 / 4 / b, 1e-3);

  // The root of frame 1 turns by 0.2 rad about z in the target and by 0.5 rad in the prediction.
  auto gt_rot = bodies::axis_angle_to_rotmat(0.4 * torch::randn({b, t, 24, 3}));
  gt_rot.select(1, 1).select(1, 0).copy_(bodies::axis_angle_to_rotmat(torch::tensor({0.0f, 0.0f, 0.2f})));
  auto rot = gt_rot.clone();
  rot.select(1, 1).select(1, 0).copy_(bodies::axis_angle_to_rotmat(torch::tensor({0.0f, 0.0f, 0.5f})));
  LossTargets targets{target, gt_rot, {}, {}};
  const BmlicapLoss rotmat_loss(body());
  const auto terms = rotmat_loss(target, rot, targets);
  EXPECT_EQ(terms.motion.item<double>(), 0.0);
  // ||Rz(0.5) - Rz(0.2)||_F^2 = ||Rz(0.3) - I||_F^2 = 4 (1 - cos 0.3), once per window.
  const double per_window_frames = static_cast<double>(b * t * 24);
  EXPECT_NEAR(terms.theta.item<double>(), 2 * 4 * (1 - std::cos(0.3)) / per_window_frames, 1e-5);
  EXPECT_GT(terms.fk.item<double>(), 0.0);  // the root turn moves every joint but the pelvis
  EXPECT_NEAR(terms.total.item<double>(), terms.theta.item<double>() + terms.fk.item<double>(), 1e-6);
  LossOptions aa;
  aa.theta = ThetaLoss::kAxisAngle;
  EXPECT_NEAR(BmlicapLoss(body(), aa)(target, rot, targets).theta.item<double>(),
              2 * 0.09 / per_window_frames, 1e-5);
  EXPECT_NEAR(rotmat_loss(target, gt_rot, targets).total.item<double>(), 0.0, 1e-9);
  // L_theta as distances: the Frobenius distance of the matrices, or the axis-angles' 0.3.
  LossOptions theta_distance;
  theta_distance.theta_norm = LossNorm::kEuclidean;
  EXPECT_NEAR(BmlicapLoss(body(), theta_distance)(target, rot, targets).theta.item<double>(),
              2 * std::sqrt(4 * (1 - std::cos(0.3))) / per_window_frames, 1e-5);
  theta_distance.theta = ThetaLoss::kAxisAngle;
  EXPECT_NEAR(BmlicapLoss(body(), theta_distance)(target, rot, targets).theta.item<double>(),
              2 * 0.3 / per_window_frames, 1e-5);
  LossOptions gt_betas;
  gt_betas.betas = FkBetas::kGt;
  EXPECT_THROW(BmlicapLoss(body(), gt_betas)(target, rot, targets), InputError);
  targets.betas = torch::zeros({b, 4});
  EXPECT_NEAR(BmlicapLoss(body(), gt_betas)(target, rot, targets).fk.item<double>(), terms.fk.item<double>(),
              1e-6);

  // L_FK squared or Euclidean: one joint 0.5 m (0.3, 0.4, 0) off the FK of exact rotations.
  LossTargets moved{target,
                    gt_rot,
                    {},
                    body()
                        ->joints(gt_rot.reshape({b * t, 24, 3, 3}), torch::zeros({b * t, 0}))
                        .view({b, t, 24, 3})
                        .clone()};
  moved.fk_joints[1][2][7].add_(torch::tensor({0.3f, 0.4f, 0.0f}));
  EXPECT_NEAR(rotmat_loss(target, gt_rot, moved).fk.item<double>(), 0.25 / per_window_frames, 1e-6);
  LossOptions euclidean;
  euclidean.fk_norm = LossNorm::kEuclidean;
  const BmlicapLoss distance_loss(body(), euclidean);
  EXPECT_NEAR(distance_loss(target, gt_rot, moved).fk.item<double>(), 0.5 / per_window_frames, 1e-5);
  // Its gradient at zero distance is finite.
  auto exact = gt_rot.clone().requires_grad_(true);
  LossTargets same{target, gt_rot, {}, {}};
  distance_loss(target, exact, same).fk.backward();
  EXPECT_TRUE(torch::isfinite(exact.grad()).all().item<bool>());
}

TEST(BmlicapModel, SwitchesAndPresets) {
  at::set_num_threads(2);
  torch::manual_seed(3);
  auto c = test_config();
  c.ik_feature = IkFeature::kTmt;
  c.rot6d = Rot6dConvention::kRow;
  c.handles_as_offsets = true;
  c.mask_same_level_causal = true;
  BmlicapModel model(c);
  EXPECT_EQ(model->ik()->options().features, c.tmt.d_model);
  EXPECT_TRUE(model->mma()->options().handles_as_offsets);
  EXPECT_TRUE(model->levels().schedule().handles_as_offsets);
  EXPECT_TRUE(model->tmt()->options().mask_same_level_causal);
  torch::NoGradGuard no_grad;
  const auto out = model->forward(make_batch(model, 1).points);
  EXPECT_TRUE(torch::allclose(out.rotmats, rot6d_to_matrix(out.rot6d, Rot6dConvention::kRow)));
  for (const char* name : {"tiny", "small", "paper"}) {
    BmlicapModel m(BmlicapConfig::preset(name));
    std::cout << "BMLiCap " << name << ": " << parameter_count(*m) << " parameters (TMT "
              << parameter_count(*m->tmt()) << ", PointNet++ " << parameter_count(*m->encoder()) << ", MMA "
              << parameter_count(*m->mma()) << ", STGCN " << parameter_count(*m->ik()) << ")\n";
  }
  EXPECT_THROW(BmlicapConfig::preset("medium"), InputError);
  auto bad = test_config();
  bad.num_points = 16;
  EXPECT_THROW(BmlicapModel{bad}, InputError);
}

// The ablation switches: full attention, joints from the finest level without MMA, one level.
TEST(BmlicapModel, AblationSwitchesRemoveTheirComponent) {
  at::set_num_threads(2);
  torch::manual_seed(4);
  auto c = test_config();
  c.block_mask = false;
  c.mma = false;
  BmlicapModel model(c);
  EXPECT_TRUE(model->mma().is_empty());
  EXPECT_EQ(model->tmt()->mask().abs().sum().item<double>(), 0.0);
  EXPECT_GT(BmlicapModel(test_config())->tmt()->mask().isinf().sum().item<int64_t>(), 0);
  torch::NoGradGuard no_grad;
  model->eval();
  const auto out = model->forward(make_batch(model, 1).points);
  EXPECT_TRUE(torch::equal(out.joints, out.levels.back().narrow(-1, 0, 3)));
  ASSERT_EQ(out.refined.size(), 3u);
  EXPECT_TRUE(torch::equal(out.refined[0], out.levels[0]));

  auto single = test_config();
  single.schedule.strides = {1};
  BmlicapModel one(single);
  const auto o = one->forward(make_batch(one, 1).points);
  ASSERT_EQ(o.levels.size(), 1u);
  EXPECT_EQ(o.levels[0].size(1), 8);
  EXPECT_EQ(one->tmt()->token_count(), 8 + 8);
  auto coarse_last = test_config();
  coarse_last.schedule.strides = {4, 2};
  EXPECT_THROW(BmlicapModel{coarse_last}, InputError);
}

}  // namespace
}  // namespace bml::capture_torch
