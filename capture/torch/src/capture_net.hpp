#pragma once
// The network a training config names (train.architecture), BMLiCap or a baseline, behind one
// forward; what training, inference and checkpoints see (private to capture_torch).
#include <torch/torch.h>

#include <bml/capture/train_config.hpp>
#include <functional>
#include <memory>

#include "bml/capture_torch/bmlicap_model.hpp"
#include "bml/capture_torch/pointnet2.hpp"

namespace bml::capture_torch {

class CaptureNet {
 public:
  explicit CaptureNet(const capture::TrainConfig& config);
  BmlicapOutput forward(const torch::Tensor& points) const { return forward_features(encode(points)); }
  // The per-frame encoder features (B, T, F) of points (B, T, N, 3), and the rest of the network.
  torch::Tensor encode(const torch::Tensor& points) const { return encode_(points); }
  BmlicapOutput forward_features(const torch::Tensor& features) const { return features_(features); }
  torch::nn::Module& module() const { return *module_; }
  // The PointNet++ encoder, or an empty holder when the architecture has none.
  PointNet2Encoder encoder() const { return encoder_; }
  // False for the baselines: they regress joints, not motion levels.
  bool has_motion_levels() const { return levels_; }

 private:
  std::shared_ptr<torch::nn::Module> module_;
  std::function<torch::Tensor(const torch::Tensor&)> encode_;
  std::function<BmlicapOutput(const torch::Tensor&)> features_;
  PointNet2Encoder encoder_{nullptr};
  bool levels_ = true;
};

}  // namespace bml::capture_torch
