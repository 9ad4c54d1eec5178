#include "training_common.hpp"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <algorithm>
#include <cmath>
#include <bml/bodies_torch/torch_body.hpp>
#include <bml/core/error.hpp>

#include "bml/capture_torch/stgcn.hpp"

namespace bml::capture_torch {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double scheduled_lr(double base, const std::string& schedule, int warmup, int64_t step, int64_t total) {
  double f = 1.0;
  if (warmup > 0 && step < warmup) f = static_cast<double>(step + 1) / warmup;
  if (schedule == "cosine" && total > 0) {
    const double p = std::clamp(static_cast<double>(step) / static_cast<double>(total), 0.0, 1.0);
    f *= 0.5 * (1.0 + std::cos(M_PI * p));
  }
  return base * f;
}

void set_lr(torch::optim::AdamW& opt, double lr) {
  for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamWOptions&>(g.options()).lr(lr);
}

void clamp_centroids(PointNet2Options& options, int64_t points) {
  // Fewer points than a stage's centroids: every point becomes a centroid.
  int64_t available = points;
  for (auto& stage : options.stages) {
    if (stage.group_all) continue;
    stage.npoint = std::min<int64_t>(stage.npoint, available);
    available = stage.npoint;
  }
}

BmlicapConfig model_config(const capture::TrainConfig& c) {
  BmlicapConfig m = BmlicapConfig::preset(c.model);
  m.schedule.frames = c.window;
  m.schedule.handles_as_offsets = c.handles_as_offsets;
  m.schedule.strides = c.level_strides;
  m.schedule.fit = capture::level_fit(c);
  m.block_mask = c.block_mask;
  m.mma = c.mma;
  m.num_points = c.points;
  clamp_centroids(m.pointnet, c.points);
  m.handles_as_offsets = c.handles_as_offsets;
  m.mask_same_level_causal = c.mask_same_level_causal;
  m.span_features = c.span_features;
  m.ik_feature = c.ik_feature == "tmt" ? IkFeature::kTmt : IkFeature::kPointNet;
  m.rot6d = c.rot6d == "row" ? Rot6dConvention::kRow : Rot6dConvention::kColumn;
  m.refine_steps = c.refine_steps;
  return m;
}

LossOptions loss_options(const capture::TrainConfig& c) {
  LossOptions l;
  l.w_motion = c.w_motion;
  l.w_theta = c.w_theta;
  l.w_fk = c.w_fk;
  l.theta = c.theta_loss == "axis_angle" ? ThetaLoss::kAxisAngle : ThetaLoss::kRotmat;
  l.betas = c.betas == "gt" ? FkBetas::kGt : FkBetas::kZero;
  const auto norm = [](const std::string& n) { return n == "euclidean" ? LossNorm::kEuclidean : LossNorm::kSquared; };
  l.motion_norm = norm(c.motion_loss);
  l.theta_norm = norm(c.theta_norm);
  l.fk_norm = norm(c.fk_loss);
  l.mask_end_handles = c.mask_end_handles;
  return l;
}

torch::Tensor to_tensor(const capture::FloatTensor& t, torch::Device device) {
  const auto host = torch::from_blob(const_cast<float*>(t.data.data()), t.shape, torch::kFloat);
  return device.is_cpu() ? host.clone() : host.to(device);
}

BatchTensors tensors(const capture::Batch& b, torch::Device device) {
  BatchTensors t;
  t.points = to_tensor(b.points, device);
  t.joints = to_tensor(b.joints, device);
  t.rotmats = bodies::axis_angle_to_rotmat(to_tensor(b.poses, device));
  t.betas = to_tensor(b.betas, device);
  t.frame_mask = to_tensor(b.padded, device).neg().add(1.0);
  for (const auto& l : b.targets) t.levels.push_back(to_tensor(l, device));
  return t;
}

torch::Tensor root_aligned_errors(const torch::Tensor& pred, const torch::Tensor& gt) {
  const auto p = pred - pred.select(-2, 0).unsqueeze(-2);
  const auto g = gt - gt.select(-2, 0).unsqueeze(-2);
  return (p - g).norm(2, -1);
}

torch::Tensor pa_errors(const torch::Tensor& pred, const torch::Tensor& gt) {
  const auto x = pred.reshape({-1, pred.size(-2), 3}).to(torch::kDouble);
  const auto y = gt.reshape({-1, gt.size(-2), 3}).to(torch::kDouble);
  const auto xm = x.mean(1, true), ym = y.mean(1, true);
  const auto x0 = x - xm, y0 = y - ym;
  const auto h = x0.transpose(1, 2).matmul(y0);
  auto svd = torch::svd(h);
  const auto u = std::get<0>(svd), s = std::get<1>(svd), v = std::get<2>(svd);
  auto d = torch::ones_like(s);
  d.select(1, 2).copy_(torch::sign(torch::det(v.matmul(u.transpose(1, 2)))));
  const auto r = v.matmul(torch::diag_embed(d)).matmul(u.transpose(1, 2));
  const auto scale = (s * d).sum(1) / x0.pow(2).sum({1, 2});
  const auto aligned = scale.view({-1, 1, 1}) * x0.matmul(r.transpose(1, 2)) + ym;
  return (aligned - y).norm(2, -1).to(torch::kFloat).view(pred.sizes().slice(0, pred.dim() - 1));
}

// Keeps freed activations in the heap instead of returning them to the kernel after every step:
// glibc maps big blocks afresh each time, and the page faults cost as much as the arithmetic.
void keep_freed_memory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
}

capture::Split split_of(const std::string& s) {
  if (s == "train") return capture::Split::kTrain;
  if (s == "val") return capture::Split::kVal;
  if (s == "all") return capture::Split::kAll;
  throw InputError("--split: expected train, val or all, got '" + s + "'");
}

}  // namespace bml::capture_torch
