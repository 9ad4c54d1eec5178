#include "bml/capture_torch/pointnet2.hpp"

#include <string>
#include <utility>

#include "bml/capture_torch/point_ops.hpp"
#include "bml/core/error.hpp"

namespace bml::capture_torch {

namespace nn = torch::nn;

PointNet2Options PointNet2Options::lite() {
  PointNet2Options o;
  o.stages = {{128, 0.2, 16, {32, 32, 64}, false},
              {64, 0.4, 16, {64, 64, 128}, false},
              {0, 0.0, 0, {128, 256, 512}, true}};
  return o;
}

SharedMlpImpl::SharedMlpImpl(int64_t in_channels, const std::vector<int64_t>& widths) {
  if (widths.empty()) throw InputError("SharedMlp: needs at least one width");
  layers_ = register_module("layers", nn::Sequential());
  int64_t c = in_channels;
  for (int64_t w : widths) {
    layers_->push_back(nn::Linear(nn::LinearOptions(c, w).bias(false)));
    layers_->push_back(nn::BatchNorm1d(w));
    layers_->push_back(nn::ReLU());
    c = w;
  }
  out_ = c;
}

torch::Tensor SharedMlpImpl::forward(const torch::Tensor& x) {
  // Channels last: one GEMM per layer over all rows, batch norm over the rows.
  auto sizes = x.sizes().vec();
  auto y = layers_->forward(x.reshape({-1, x.size(-1)}));
  sizes.back() = out_;
  return y.view(sizes);
}

SetAbstractionImpl::SetAbstractionImpl(int64_t in_features, SetAbstractionOptions options,
                                       bool fps_skip_near_origin)
    : options_(std::move(options)), skip_(fps_skip_near_origin) {
  if (!options_.group_all && (options_.npoint < 1 || options_.nsample < 1 || options_.radius <= 0.0)) {
    throw InputError("SetAbstraction: needs npoint, nsample and radius > 0 unless group_all");
  }
  mlp_ = register_module("mlp", SharedMlp(in_features + 3, options_.mlp));
}

PointLevel SetAbstractionImpl::forward(const PointLevel& in) {
  const auto& xyz = in.xyz;
  const int64_t b = xyz.size(0);
  torch::Tensor grouped, new_xyz;
  if (options_.group_all) {
    new_xyz = torch::zeros({b, 1, 3}, xyz.options());
    grouped = in.features.defined() ? torch::cat({xyz, in.features}, -1) : xyz;
    grouped = grouped.unsqueeze(1);  // (B, 1, N, C)
  } else {
    if (options_.npoint > xyz.size(1)) {
      throw InputError("SetAbstraction: " + std::to_string(options_.npoint) + " centroids from " +
                       std::to_string(xyz.size(1)) + " points");
    }
    const auto centroid_idx = farthest_point_sample(xyz, options_.npoint, skip_);
    new_xyz = gather_points(xyz, centroid_idx);
    const auto idx = ball_query(xyz, new_xyz, options_.radius, options_.nsample);
    grouped = group_points(xyz, idx) - new_xyz.unsqueeze(2);  // (B, S, k, 3)
    if (in.features.defined()) grouped = torch::cat({grouped, group_points(in.features, idx)}, -1);
  }
  auto y = mlp_->forward(grouped);      // (B, S, k, C')
  auto pooled = std::get<0>(y.max(2));  // (B, S, C')
  return {new_xyz, pooled};
}

PointNet2EncoderImpl::PointNet2EncoderImpl(PointNet2Options options) : options_(std::move(options)) {
  if (options_.stages.empty()) throw InputError("PointNet2Encoder: needs at least one stage");
  int64_t c = 0;
  for (size_t i = 0; i < options_.stages.size(); ++i) {
    if (options_.stages[i].mlp.empty()) throw InputError("PointNet2Encoder: empty stage MLP");
    stages_.push_back(register_module("sa" + std::to_string(i + 1),
                                      SetAbstraction(c, options_.stages[i], options_.fps_skip_near_origin)));
    c = options_.stages[i].mlp.back();
  }
}

std::vector<PointLevel> PointNet2EncoderImpl::forward_levels(const torch::Tensor& points) {
  if (points.dim() != 3 || points.size(2) != 3)
    throw InputError("PointNet2Encoder: points must be (B, N, 3)");
  std::vector<PointLevel> levels{{points, torch::Tensor()}};
  for (auto& sa : stages_) levels.push_back(sa->forward(levels.back()));
  return levels;
}

torch::Tensor PointNet2EncoderImpl::forward(const torch::Tensor& points) {
  auto last = forward_levels(points).back().features;  // (B, S, C)
  return std::get<0>(last.max(1));
}

torch::Tensor interpolate_features(const torch::Tensor& unknown_xyz, const torch::Tensor& known_xyz,
                                   const torch::Tensor& known_features) {
  const int64_t b = unknown_xyz.size(0), n = unknown_xyz.size(1), m = known_xyz.size(1);
  if (m == 1) return known_features.expand({b, n, known_features.size(2)});
  torch::Tensor idx, weight;
  {
    torch::NoGradGuard no_grad;
    const auto d = unknown_xyz.detach().unsqueeze(2) - known_xyz.detach().unsqueeze(1);
    const auto d2 = (d * d).sum(-1);  // (B, n, m)
    auto [dist2, nearest] = d2.topk(std::min<int64_t>(3, m), 2, /*largest=*/false);
    weight = 1.0 / (dist2.clamp_min(0).sqrt() + 1e-8);
    weight = weight / weight.sum(2, true);
    idx = nearest;
  }
  return (group_points(known_features, idx) * weight.unsqueeze(-1)).sum(2);
}

PointNet2PretrainImpl::PointNet2PretrainImpl(PointNet2Encoder encoder, PointNet2PretrainOptions options)
    : options_(std::move(options)), encoder_(std::move(encoder)) {
  register_module("encoder", encoder_);
  const auto& stages = encoder_->options().stages;
  if (options_.fp_mlps.size() != stages.size()) {
    throw InputError("PointNet2Pretrain: needs one FP MLP per encoder stage");
  }
  // Stage widths, input level first (its skip features are its xyz).
  std::vector<int64_t> widths{3};
  for (const auto& s : stages) widths.push_back(s.mlp.back());
  int64_t c = widths.back();
  for (size_t i = 0; i < stages.size(); ++i) {
    const int64_t skip = widths[stages.size() - 1 - i];
    fp_.push_back(register_module("fp" + std::to_string(i + 1), SharedMlp(c + skip, options_.fp_mlps[i])));
    c = options_.fp_mlps[i].back();
  }
  seg_head_ = register_module(
      "seg_head",
      nn::Sequential(nn::Conv1d(nn::Conv1dOptions(c, c, 1).bias(false)), nn::BatchNorm1d(c), nn::ReLU(),
                     nn::Dropout(options_.dropout), nn::Conv1d(c, options_.parts, 1)));
  joint_head_ = register_module(
      "joint_head",
      nn::Sequential(nn::Linear(encoder_->options().feature_dim(), options_.joint_hidden), nn::ReLU(),
                     nn::Dropout(options_.dropout), nn::Linear(options_.joint_hidden, options_.joints * 3)));
}

PretrainOutput PointNet2PretrainImpl::forward(const torch::Tensor& points) {
  auto levels = encoder_->forward_levels(points);
  const auto global = std::get<0>(levels.back().features.max(1));
  torch::Tensor feat = levels.back().features;
  for (size_t i = 0; i < fp_.size(); ++i) {
    const auto& coarse = levels[levels.size() - 1 - i];
    const auto& fine = levels[levels.size() - 2 - i];
    auto up = interpolate_features(fine.xyz, coarse.xyz, feat);
    auto skip = fine.features.defined() ? fine.features : fine.xyz;
    feat = fp_[i]->forward(torch::cat({up, skip}, -1));  // (B, n, C')
  }
  auto logits = seg_head_->forward(feat.transpose(1, 2)).transpose(1, 2);
  auto joints = joint_head_->forward(global).view({points.size(0), options_.joints, 3});
  return {global, logits, joints};
}

}  // namespace bml::capture_torch
