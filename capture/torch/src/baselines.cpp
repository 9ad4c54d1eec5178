#include "bml/capture_torch/baselines.hpp"

#include <utility>

#include "bml/core/error.hpp"

namespace bml::capture_torch {

namespace {

int64_t hidden_for(const std::string& size) {
  if (size == "tiny") return 128;
  if (size == "small") return 256;
  if (size == "paper") return 512;
  throw InputError("baseline size '" + size + "' is not one of tiny, small, paper");
}

}  // namespace

int64_t RecurrentCaptureConfig::feature_dim() const {
  return encoder == FrameEncoder::kPointNet2 ? pointnet2.feature_dim() : pointnet.back();
}

RecurrentCaptureConfig RecurrentCaptureConfig::lidarcap(const std::string& size) {
  RecurrentCaptureConfig c;
  c.encoder = FrameEncoder::kPointNet2;
  c.gru_hidden = hidden_for(size);
  if (size == "tiny") c.pointnet2 = PointNet2Options::lite();
  return c;
}

RecurrentCaptureConfig RecurrentCaptureConfig::livehps(const std::string& size) {
  RecurrentCaptureConfig c;
  c.encoder = FrameEncoder::kPointNet;
  c.gru_hidden = hidden_for(size);
  if (size == "tiny") c.pointnet = {64, 128, 256};
  return c;
}

RecurrentCaptureImpl::RecurrentCaptureImpl(RecurrentCaptureConfig config) : config_(std::move(config)) {
  auto& c = config_;
  if (c.gru_hidden < 1 || c.gru_layers < 1) throw InputError("RecurrentCapture: GRU sizes must be >= 1");
  if (c.encoder == FrameEncoder::kPointNet2) {
    pointnet2_ = register_module("encoder", PointNet2Encoder(c.pointnet2));
  } else {
    if (c.pointnet.empty()) throw InputError("RecurrentCapture: PointNet needs at least one width");
    pointnet_ = register_module("pointnet", SharedMlp(3, c.pointnet));
  }
  const int64_t f = c.feature_dim();
  gru_ = register_module(
      "gru", torch::nn::GRU(
                 torch::nn::GRUOptions(f, c.gru_hidden).num_layers(c.gru_layers).bidirectional(true).batch_first(true)));
  head_ = register_module("head", torch::nn::Linear(2 * c.gru_hidden, 24 * 3));
  c.stgcn.joints = 24;
  c.stgcn.features = f;
  ik_ = register_module("ik", StgcnIk(c.stgcn));
}

BmlicapOutput RecurrentCaptureImpl::forward(const torch::Tensor& points) {
  return forward_features(encode(points));
}

torch::Tensor RecurrentCaptureImpl::encode(const torch::Tensor& points) {
  const auto& c = config_;
  if (points.dim() != 4 || points.size(1) != c.frames || points.size(3) != 3) {
    throw InputError("RecurrentCapture: points must be (B, " + std::to_string(c.frames) + ", N, 3)");
  }
  const int64_t b = points.size(0), t = points.size(1), n = points.size(2);
  const auto flat = points.reshape({b * t, n, 3});
  const torch::Tensor features = c.encoder == FrameEncoder::kPointNet2
                                     ? pointnet2_->forward(flat)
                                     : std::get<0>(pointnet_->forward(flat).max(1));
  return features.view({b, t, -1});
}

BmlicapOutput RecurrentCaptureImpl::forward_features(const torch::Tensor& features) {
  const auto& c = config_;
  if (features.dim() != 3 || features.size(1) != c.frames || features.size(2) != c.feature_dim()) {
    throw InputError("RecurrentCapture: features must be (B, " + std::to_string(c.frames) + ", " +
                     std::to_string(c.feature_dim()) + ")");
  }
  const int64_t b = features.size(0), t = features.size(1);
  // The sequence through the GRU and a linear joint head, then the IK.
  const auto sequence = std::get<0>(gru_->forward(features));
  BmlicapOutput out;
  out.frame_features = features;
  out.joints = head_->forward(sequence).view({b, t, 24, 3});
  out.step_joints.push_back(out.joints);
  out.rot6d = ik_->forward(out.joints, features);
  out.rotmats = rot6d_to_matrix(out.rot6d, c.rot6d);
  return out;
}

}  // namespace bml::capture_torch
