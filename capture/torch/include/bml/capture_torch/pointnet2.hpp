#pragma once
// PointNet++ SSG encoder in the LiDARCap configuration (method doc §10) and a pre-training head.
// Grouping is [xyz - centroid, features] (xyz first); shared MLPs are per-point Linear (no bias) +
// BN + ReLU (Conv 1x1 in LiDARCap) followed by a max over the group. Group-all concatenates uncentred xyz.
#include <torch/torch.h>

#include <vector>

namespace bml::capture_torch {

struct SetAbstractionOptions {
  int64_t npoint = 0;  // FPS centroids (unused with group_all)
  double radius = 0.0;
  int64_t nsample = 0;
  std::vector<int64_t> mlp;  // output widths; the input width is the previous features + 3
  bool group_all = false;
};

struct PointNet2Options {
  std::vector<SetAbstractionOptions> stages = {{256, 0.2, 32, {64, 64, 128}, false},
                                               {128, 0.4, 32, {128, 128, 256}, false},
                                               {0, 0.0, 0, {256, 512, 1024}, true}};
  bool fps_skip_near_origin = true;
  int64_t feature_dim() const { return stages.back().mlp.back(); }
  // A CPU-sized encoder (about 13x fewer multiply-adds per frame than LiDARCap's): SA(128, 0.2,
  // 16, 32-32-64), SA(64, 0.4, 16, 64-64-128), group-all 128-256-512; used by the tiny model.
  static PointNet2Options lite();
};

// Linear (no bias) + batch norm + ReLU per width, channels last: (..., C) -> (..., C'); the same
// function as LiDARCap's Conv2d 1x1 + BN2d + ReLU on (B, C, S, k), as one GEMM per layer.
class SharedMlpImpl : public torch::nn::Module {
 public:
  SharedMlpImpl(int64_t in_channels, const std::vector<int64_t>& widths);
  torch::Tensor forward(const torch::Tensor& x);
  int64_t out_channels() const { return out_; }

 private:
  torch::nn::Sequential layers_;
  int64_t out_ = 0;
};
TORCH_MODULE(SharedMlp);

// Positions (B, S, 3) and features (B, S, C) of one level; features are undefined for raw input.
struct PointLevel {
  torch::Tensor xyz;
  torch::Tensor features;
};

class SetAbstractionImpl : public torch::nn::Module {
 public:
  SetAbstractionImpl(int64_t in_features, SetAbstractionOptions options, bool fps_skip_near_origin = true);
  PointLevel forward(const PointLevel& in);
  const SetAbstractionOptions& options() const { return options_; }

 private:
  SetAbstractionOptions options_;
  bool skip_;
  SharedMlp mlp_{nullptr};
};
TORCH_MODULE(SetAbstraction);

class PointNet2EncoderImpl : public torch::nn::Module {
 public:
  explicit PointNet2EncoderImpl(PointNet2Options options = {});
  // Clouds (B, N, 3) -> global feature (B, feature_dim).
  torch::Tensor forward(const torch::Tensor& points);
  // The input level followed by the output of every stage (for feature propagation).
  std::vector<PointLevel> forward_levels(const torch::Tensor& points);
  const PointNet2Options& options() const { return options_; }

 private:
  PointNet2Options options_;
  std::vector<SetAbstraction> stages_;
};
TORCH_MODULE(PointNet2Encoder);

// Inverse-distance interpolation from the 3 nearest known points (PointNet++ three_nn /
// three_interpolate): unknown (B, n, 3), known (B, m, 3), features (B, m, C) -> (B, n, C).
// With m == 1 the single feature is broadcast.
torch::Tensor interpolate_features(const torch::Tensor& unknown_xyz, const torch::Tensor& known_xyz,
                                   const torch::Tensor& known_features);

struct PointNet2PretrainOptions {
  int64_t parts = 24;
  int64_t joints = 24;
  // Feature-propagation widths, coarsest stage first (one list per encoder stage).
  std::vector<std::vector<int64_t>> fp_mlps = {{256, 256}, {256, 128}, {128, 128, 128}};
  int64_t joint_hidden = 512;
  double dropout = 0.5;
};

struct PretrainOutput {
  torch::Tensor global;       // (B, feature_dim)
  torch::Tensor part_logits;  // (B, N, parts)
  torch::Tensor joints;       // (B, joints, 3)
};

// Pre-training on synthetic instances: per-point body-part logits through feature propagation
// (coarse to fine, each FP = interpolate + concat skip features + shared MLP; the input level's
// skip features are its xyz) and joint regression from the global feature (MLP -> joints x 3).
class PointNet2PretrainImpl : public torch::nn::Module {
 public:
  explicit PointNet2PretrainImpl(PointNet2Encoder encoder, PointNet2PretrainOptions options = {});
  PretrainOutput forward(const torch::Tensor& points);
  PointNet2Encoder encoder() const { return encoder_; }

 private:
  PointNet2PretrainOptions options_;
  PointNet2Encoder encoder_{nullptr};
  std::vector<SharedMlp> fp_;
  torch::nn::Sequential seg_head_{nullptr};
  torch::nn::Sequential joint_head_{nullptr};
};
TORCH_MODULE(PointNet2Pretrain);

}  // namespace bml::capture_torch
