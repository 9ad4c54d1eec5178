#include "bml/capture_torch/bmlicap_model.hpp"

#include <string>
#include <utility>

#include "bml/core/error.hpp"

namespace bml::capture_torch {

namespace {

BmlicapConfig with_tmt(const TmtOptions& tmt, int64_t hidden) {
  BmlicapConfig c;
  c.tmt = tmt;
  c.mma_hidden = hidden;
  return c;
}

// The config with the top-level switches copied into the parts.
BmlicapConfig resolved(BmlicapConfig c) {
  if (c.refine_steps < 1) throw InputError("BmlicapModel: refine_steps must be >= 1");
  if (c.joints != 24) throw InputError("BmlicapModel: the SMPL IK needs 24 joints");
  if (c.schedule.strides.empty() || c.schedule.strides.back() != 1)
    throw InputError("BmlicapModel: the finest level must have stride 1 (level_strides ends in 1)");
  c.schedule.handles_as_offsets = c.handles_as_offsets;
  c.tmt.block_mask = c.block_mask;
  c.tmt.mask_same_level_causal = c.mask_same_level_causal;
  c.tmt.span_features = c.span_features;
  c.tmt.joints = c.joints;
  c.tmt.in_features = c.pointnet.feature_dim();
  c.stgcn.joints = c.joints;
  c.stgcn.features = c.ik_feature == IkFeature::kPointNet ? c.pointnet.feature_dim() : c.tmt.d_model;
  for (const auto& s : c.pointnet.stages) {
    if (!s.group_all && s.npoint > c.num_points) {
      throw InputError("BmlicapModel: " + std::to_string(s.npoint) + " centroids from " +
                       std::to_string(c.num_points) + " points");
    }
  }
  return c;
}

std::vector<std::vector<int>> anchor_frames(const capture::LevelBuilder& levels) {
  std::vector<std::vector<int>> out;
  for (int l = 0; l < levels.levels(); ++l) out.push_back(levels.anchor_frames(l));
  return out;
}

}  // namespace

capture::LevelSchedule BmlicapConfig::default_schedule() {
  capture::LevelSchedule s;
  s.frames = 16;
  s.strides = {4, 2, 1};
  return s;
}

BmlicapConfig BmlicapConfig::tiny() {
  BmlicapConfig c = with_tmt(TmtOptions::tiny(), 128);
  c.pointnet = PointNet2Options::lite();
  return c;
}
BmlicapConfig BmlicapConfig::small() {
  return with_tmt(TmtOptions::small(), 256);
}
BmlicapConfig BmlicapConfig::paper() {
  return with_tmt(TmtOptions::paper(), 512);
}

BmlicapConfig BmlicapConfig::preset(const std::string& name) {
  if (name == "tiny") return tiny();
  if (name == "small") return small();
  if (name == "paper") return paper();
  throw InputError("model preset '" + name + "' is not one of tiny, small, paper");
}

BmlicapModelImpl::BmlicapModelImpl(BmlicapConfig config)
    : config_(resolved(std::move(config))), levels_(config_.schedule) {
  const auto& c = config_;
  encoder_ = register_module("encoder", PointNet2Encoder(c.pointnet));
  tmt_ = register_module("tmt", Tmt(c.tmt, c.schedule.frames, anchor_frames(levels_)));
  MmaOptions mma;
  mma.joints = c.joints;
  mma.hidden = c.mma_hidden;
  mma.handles_as_offsets = c.handles_as_offsets;
  mma.residual = c.mma_residual;
  if (c.mma) mma_ = register_module("mma", Mma(levels_, mma));
  ik_ = register_module("ik", StgcnIk(c.stgcn));
  if (c.refine_steps > 1) {
    feedback_ = register_module("feedback", torch::nn::Linear(c.joints * 3, c.tmt.d_model));
    torch::NoGradGuard no_grad;
    feedback_->weight.zero_();
    feedback_->bias.zero_();
  }
}

BmlicapOutput BmlicapModelImpl::forward(const torch::Tensor& points) {
  return forward_features(encode(points));
}

torch::Tensor BmlicapModelImpl::encode(const torch::Tensor& points) {
  const auto& c = config_;
  if (points.dim() != 4 || points.size(1) != c.schedule.frames || points.size(3) != 3) {
    throw InputError("BmlicapModel: points must be (B, " + std::to_string(c.schedule.frames) + ", N, 3)");
  }
  const int64_t b = points.size(0), t = points.size(1), n = points.size(2);
  return encoder_->forward(points.reshape({b * t, n, 3})).view({b, t, -1});
}

BmlicapOutput BmlicapModelImpl::forward_features(const torch::Tensor& features) {
  const auto& c = config_;
  BmlicapOutput out;
  out.frame_features = features;
  TmtOutput tokens;
  torch::Tensor extra;
  for (int step = 0; step < c.refine_steps; ++step) {
    if (step > 0) {
      auto prev = c.detach_feedback ? out.joints.detach() : out.joints;
      extra = feedback_->forward(prev.flatten(2));
    }
    tokens = tmt_->forward(features, extra);
    if (c.mma) {
      auto aggregated = mma_->forward(tokens.levels);
      out.refined = std::move(aggregated.refined);
      out.joints = aggregated.joints;
    } else {
      out.refined = tokens.levels;
      out.joints = tokens.levels.back().narrow(-1, 0, 3);
    }
    out.levels = std::move(tokens.levels);
    out.step_joints.push_back(out.joints);
  }
  const auto& ik_feature = c.ik_feature == IkFeature::kPointNet ? features : tokens.point_tokens;
  out.rot6d = ik_->forward(out.joints, ik_feature);
  out.rotmats = rot6d_to_matrix(out.rot6d, c.rot6d);
  return out;
}

int64_t parameter_count(const torch::nn::Module& module) {
  int64_t n = 0;
  for (const auto& p : module.parameters()) n += p.numel();
  return n;
}

}  // namespace bml::capture_torch
