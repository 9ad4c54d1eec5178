#pragma once
// MMA, the Multi-level Motion Aggregator (method doc §8): coarse to fine,
//   M'_1 = M̂_1,  R = Resample_{l->l+1}(M'_l),  M'_{l+1} = base + MLP([R ; M̂_{l+1}])
// with base = M̂_{l+1} (the doc's residual, default) or R; Ĵ = position part of M'_L.
#include <torch/torch.h>

#include <vector>

#include "bml/capture/levels.hpp"
#include "bml/capture_torch/resample_torch.hpp"

namespace bml::capture_torch {

enum class MmaResidual { kPrediction, kResampled };

struct MmaOptions {
  int64_t joints = 24;
  int64_t hidden = 512;
  bool handles_as_offsets = false;  // levels are [J, C_in - J, C_out - J]; Resample runs on points
  MmaResidual residual = MmaResidual::kPrediction;
};

struct MmaOutput {
  std::vector<torch::Tensor> refined;    // M'_l (B, M_l, K, 9), coarse first
  std::vector<torch::Tensor> resampled;  // R for levels 2..L (B, M_{l+1}, K, 9), same form as the levels
  torch::Tensor joints;                  // Ĵ (B, T, K, 3)
};

class MmaImpl : public torch::nn::Module {
 public:
  // One Resample per level pair from the builder's knots; the finest stride must be 1.
  MmaImpl(const capture::LevelBuilder& levels, MmaOptions options = {});
  MmaOutput forward(const std::vector<torch::Tensor>& levels);
  const MmaOptions& options() const { return options_; }
  // The MLP of level pair l -> l + 1 (e.g. to zero its output in tests).
  torch::nn::Sequential mlp(size_t pair) const { return mlps_.at(pair); }

 private:
  MmaOptions options_;
  std::vector<int64_t> sizes_;
  std::vector<Resample> resample_;
  std::vector<torch::nn::Sequential> mlps_;
};
TORCH_MODULE(Mma);

}  // namespace bml::capture_torch
