#pragma once
// The BMLiCap training loss (method doc §11): L = w_M L_M + w_theta L_theta + w_FK L_FK with
//   L_M     = sum_l (1 / M_l) ||M̂_l - M_l||_F^2          (per window, optional end-handle mask)
//   L_theta = (1 / (K T)) sum_t ||theta_t - thetâ_t||_F^2  (rotation matrices or axis-angle)
//   L_FK    = (1 / (K T)) sum_t ||J_t - FK(thetâ_t, beta)||^2
// each averaged over the batch.
#include <torch/torch.h>

#include <memory>
#include <vector>

#include "bml/bodies_torch/torch_body.hpp"
#include "bml/capture_torch/bmlicap_model.hpp"

namespace bml::capture_torch {

enum class ThetaLoss { kRotmat, kAxisAngle };
enum class FkBetas { kZero, kGt };
// A term per point (L_M: each anchor and handle; L_theta: each joint's matrix or axis-angle;
// L_FK: each joint): the squared distance (the paper's) or the distance itself (MPJPE, whose
// minimiser under an ambiguous pose is the likelier mode, not the mean of the modes).
enum class LossNorm { kSquared, kEuclidean };

struct LossOptions {
  double w_motion = 0.5;
  double w_theta = 1.0;
  double w_fk = 1.0;
  ThetaLoss theta = ThetaLoss::kRotmat;
  FkBetas betas = FkBetas::kZero;
  LossNorm motion_norm = LossNorm::kSquared;
  LossNorm theta_norm = LossNorm::kSquared;
  LossNorm fk_norm = LossNorm::kSquared;
  bool mask_end_handles = false;  // drop the unused first in-handle and last out-handle from L_M
};

struct LossTargets {
  std::vector<torch::Tensor> levels;  // M_l (B, M_l, K, 9), in the same form as the predictions
  torch::Tensor rotmats;              // (B, T, 24, 3, 3)
  torch::Tensor betas;                // (B, nb); required with FkBetas::kGt
  // FK target (B, T, 24, 3); when undefined, FK of the GT rotations with the same betas and no
  // translation (LiDARCap's root-relative convention).
  torch::Tensor fk_joints;
};

struct LossTerms {
  torch::Tensor total;
  torch::Tensor motion;
  torch::Tensor theta;
  torch::Tensor fk;
};

// L_M alone: predictions and targets (B, M_l, K, 9) per level.
torch::Tensor motion_loss(const std::vector<torch::Tensor>& predicted,
                          const std::vector<torch::Tensor>& target, bool mask_end_handles = false,
                          LossNorm norm = LossNorm::kSquared);

class BmlicapLoss {
 public:
  explicit BmlicapLoss(std::shared_ptr<const bodies::TorchBody> body, LossOptions options = {});
  // levels M̂_l and predicted rotations (B, T, 24, 3, 3).
  LossTerms operator()(const std::vector<torch::Tensor>& levels, const torch::Tensor& rotmats,
                       const LossTargets& target) const;
  LossTerms operator()(const BmlicapOutput& output, const LossTargets& target) const {
    return (*this)(output.levels, output.rotmats, target);
  }
  // The baselines' loss: the motion term replaced by the joint term
  // L_J = (1 / (K T)) sum_t ||Ĵ_t - J_t||^2 on joints (B, T, K, 3), weighted by w_motion.
  LossTerms joints(const torch::Tensor& joints, const torch::Tensor& target_joints,
                   const torch::Tensor& rotmats, const LossTargets& target) const;
  const LossOptions& options() const { return options_; }

 private:
  torch::Tensor fk(const torch::Tensor& rotmats, const torch::Tensor& betas) const;  // (B, T, 24, 3)
  // L_theta and L_FK into out; total = w_motion * out.motion + the two.
  void rotation_terms(const torch::Tensor& rotmats, const LossTargets& target, LossTerms& out) const;
  std::shared_ptr<const bodies::TorchBody> body_;
  LossOptions options_;
};

}  // namespace bml::capture_torch
