#pragma once
// The full BMLiCap network (method doc §1): points (B, T, N, 3) -> PointNet++ per frame -> TMT ->
// MMA -> STGCN IK -> 6D -> rotation matrices. All hyper-parameters sit in BmlicapConfig.
#include <torch/torch.h>

#include <string>
#include <vector>

#include "bml/capture/levels.hpp"
#include "bml/capture_torch/mma.hpp"
#include "bml/capture_torch/pointnet2.hpp"
#include "bml/capture_torch/stgcn.hpp"
#include "bml/capture_torch/tmt.hpp"

namespace bml::capture_torch {

// Which per-frame feature the IK solver gets next to the joints.
enum class IkFeature { kPointNet, kTmt };

// The top-level switches are authoritative: the model writes handles_as_offsets into the
// schedule and MMA, mask_same_level_causal, span_features and joints into the TMT, and the feature widths into
// the TMT input and the STGCN.
struct BmlicapConfig {
  capture::LevelSchedule schedule = default_schedule();  // T = 16, strides {4, 2, 1}
  int64_t joints = 24;
  int64_t num_points = 512;
  PointNet2Options pointnet;
  TmtOptions tmt;  // paper size
  int64_t mma_hidden = 512;
  MmaResidual mma_residual = MmaResidual::kPrediction;
  StgcnOptions stgcn;
  IkFeature ik_feature = IkFeature::kPointNet;
  Rot6dConvention rot6d = Rot6dConvention::kColumn;
  bool block_mask = true;
  bool mask_same_level_causal = false;
  // Motion tokens also carry their anchor span's mean PointNet++ feature (TmtOptions::span_features).
  bool span_features = false;
  bool handles_as_offsets = false;
  // MMA's top-down fusion; off (the ablation): the joints are the finest level's positions.
  bool mma = true;
  // Iterative refinement: run TMT + MMA this many times on the same PointNet++ features, adding
  // Linear(K*3 -> d) of the previous step's joints (zero-initialised) to the point tokens.
  int refine_steps = 1;
  bool detach_feedback = false;

  static capture::LevelSchedule default_schedule();
  static BmlicapConfig tiny();   // TMT tiny, MMA hidden 128
  static BmlicapConfig small();  // TMT small, MMA hidden 256
  static BmlicapConfig paper();  // TMT paper, MMA hidden 512
  static BmlicapConfig preset(const std::string& name);
};

struct BmlicapOutput {
  std::vector<torch::Tensor> levels;       // M̂_l (B, M_l, K, 9), coarse first (last step)
  std::vector<torch::Tensor> refined;      // M'_l from MMA (last step)
  torch::Tensor joints;                    // Ĵ (B, T, K, 3)
  std::vector<torch::Tensor> step_joints;  // Ĵ after each refinement step
  torch::Tensor rot6d;                     // (B, T, 24, 6)
  torch::Tensor rotmats;                   // (B, T, 24, 3, 3)
  torch::Tensor frame_features;            // PointNet++ features (B, T, F)
};

class BmlicapModelImpl : public torch::nn::Module {
 public:
  explicit BmlicapModelImpl(BmlicapConfig config = {});
  // points (B, T, N, 3).
  BmlicapOutput forward(const torch::Tensor& points);
  // The PointNet++ features (B, T, F) of points (B, T, N, 3).
  torch::Tensor encode(const torch::Tensor& points);
  // From cached PointNet++ features (B, T, F), skipping the encoder.
  BmlicapOutput forward_features(const torch::Tensor& features);

  const BmlicapConfig& config() const { return config_; }
  const capture::LevelBuilder& levels() const { return levels_; }
  PointNet2Encoder encoder() const { return encoder_; }
  Tmt tmt() const { return tmt_; }
  Mma mma() const { return mma_; }  // null without MMA
  StgcnIk ik() const { return ik_; }

 private:
  BmlicapConfig config_;
  capture::LevelBuilder levels_;
  PointNet2Encoder encoder_{nullptr};
  Tmt tmt_{nullptr};
  Mma mma_{nullptr};
  StgcnIk ik_{nullptr};
  torch::nn::Linear feedback_{nullptr};
};
TORCH_MODULE(BmlicapModel);

// Number of scalar parameters (trainable or not) of a module and its children.
int64_t parameter_count(const torch::nn::Module& module);

}  // namespace bml::capture_torch
