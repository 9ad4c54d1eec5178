#pragma once
// Baselines on BMLiCap's data path (evaluation protocol): per-frame point features, a
// bidirectional GRU that regresses the joints directly, and the same STGCN IK.
//   LiDARCap-like: PointNet++ per frame -> biGRU -> joints -> STGCN IK.
//   LiveHPS-like:  PointNet per frame   -> biGRU -> joints -> STGCN IK.
// They answer with a BmlicapOutput that has no motion levels (levels and refined are empty).
#include <torch/torch.h>

#include <string>
#include <vector>

#include "bml/capture_torch/bmlicap_model.hpp"
#include "bml/capture_torch/pointnet2.hpp"
#include "bml/capture_torch/stgcn.hpp"

namespace bml::capture_torch {

enum class FrameEncoder { kPointNet2, kPointNet };

struct RecurrentCaptureConfig {
  FrameEncoder encoder = FrameEncoder::kPointNet2;
  PointNet2Options pointnet2;                        // kPointNet2
  std::vector<int64_t> pointnet = {64, 128, 1024};   // kPointNet: shared MLP widths, max-pooled
  int64_t gru_hidden = 512;
  int64_t gru_layers = 2;
  int64_t frames = 16;
  int64_t num_points = 512;
  StgcnOptions stgcn;
  Rot6dConvention rot6d = Rot6dConvention::kColumn;

  int64_t feature_dim() const;
  // Sizes as BMLiCap's presets (tiny, small, paper) for the two architectures.
  static RecurrentCaptureConfig lidarcap(const std::string& size);
  static RecurrentCaptureConfig livehps(const std::string& size);
};

class RecurrentCaptureImpl : public torch::nn::Module {
 public:
  explicit RecurrentCaptureImpl(RecurrentCaptureConfig config);
  // points (B, T, N, 3) -> joints (B, T, 24, 3), 6D and matrices (levels empty).
  BmlicapOutput forward(const torch::Tensor& points);
  // The per-frame features (B, T, F) of points (B, T, N, 3), and the rest of the network from them.
  torch::Tensor encode(const torch::Tensor& points);
  BmlicapOutput forward_features(const torch::Tensor& features);
  const RecurrentCaptureConfig& config() const { return config_; }
  // The PointNet++ encoder (empty holder for the PointNet architecture).
  PointNet2Encoder encoder() const { return pointnet2_; }

 private:
  RecurrentCaptureConfig config_;
  PointNet2Encoder pointnet2_{nullptr};
  SharedMlp pointnet_{nullptr};
  torch::nn::GRU gru_{nullptr};
  torch::nn::Linear head_{nullptr};
  StgcnIk ik_{nullptr};
};
TORCH_MODULE(RecurrentCapture);

}  // namespace bml::capture_torch
