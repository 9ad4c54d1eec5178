#include "bml/capture_torch/loss.hpp"

#include <string>
#include <utility>

#include "bml/capture/levels.hpp"
#include "bml/capture_torch/stgcn.hpp"
#include "bml/core/error.hpp"

namespace bml::capture_torch {

namespace {

torch::Tensor end_mask(int64_t anchors, int64_t joints, const torch::Tensor& like) {
  const capture::Trajectory m = capture::end_handle_mask(static_cast<int>(anchors), static_cast<int>(joints));
  auto t = torch::from_blob(const_cast<double*>(m.data()), {anchors, joints, 9}, torch::kDouble).clone();
  return t.to(like.options().requires_grad(false));
}

void check_rotmats(const torch::Tensor& r, const char* what) {
  if (!r.defined() || r.dim() != 5 || r.size(2) != 24 || r.size(3) != 3 || r.size(4) != 3) {
    throw InputError(std::string("BmlicapLoss: ") + what + " must be (B, T, 24, 3, 3)");
  }
}

// The sum over points of their squared distances, or of the distances through sqrt(d^2 + eps^2)
// (finite gradients at zero); sq holds squared differences whose last `dims` axes make one point.
torch::Tensor point_sum(const torch::Tensor& sq, LossNorm norm, int64_t dims) {
  if (norm == LossNorm::kSquared) return sq.sum();
  torch::Tensor d2 = sq;
  for (int64_t i = 0; i < dims; ++i) d2 = d2.sum(-1);
  return (d2 + 1e-12).sqrt().sum();
}

}  // namespace

torch::Tensor motion_loss(const std::vector<torch::Tensor>& predicted,
                          const std::vector<torch::Tensor>& target, bool mask_end_handles, LossNorm norm) {
  if (predicted.empty() || predicted.size() != target.size()) {
    throw InputError("motion_loss: needs the same non-zero number of predicted and target levels");
  }
  torch::Tensor total;
  for (size_t l = 0; l < predicted.size(); ++l) {
    const auto& p = predicted[l];
    if (p.dim() != 4 || p.size(3) != 9 || !p.sizes().equals(target[l].sizes())) {
      throw InputError("motion_loss: level " + std::to_string(l + 1) + " must be (B, M, K, 9) in both");
    }
    auto sq = (p - target[l]).pow(2);
    if (mask_end_handles) sq = sq * end_mask(p.size(1), p.size(2), p);
    const std::vector<int64_t> points = {p.size(0), p.size(1), p.size(2), 3, 3};
    auto term = point_sum(sq.reshape(points), norm, 1) / static_cast<double>(p.size(0) * p.size(1));
    total = total.defined() ? total + term : term;
  }
  return total;
}

BmlicapLoss::BmlicapLoss(std::shared_ptr<const bodies::TorchBody> body, LossOptions options)
    : body_(std::move(body)), options_(std::move(options)) {
  if (!body_) throw InputError("BmlicapLoss: needs a body model");
}

torch::Tensor BmlicapLoss::fk(const torch::Tensor& rotmats, const torch::Tensor& betas) const {
  const int64_t b = rotmats.size(0), t = rotmats.size(1);
  torch::Tensor beta;
  if (options_.betas == FkBetas::kZero) {
    beta = torch::zeros({b * t, 0}, rotmats.options());
  } else {
    if (!betas.defined() || betas.dim() != 2 || betas.size(0) != b) {
      throw InputError("BmlicapLoss: GT betas must be (B, nb)");
    }
    beta =
        betas.to(rotmats.dtype()).unsqueeze(1).expand({b, t, betas.size(1)}).reshape({b * t, betas.size(1)});
  }
  return body_->joints(rotmats.reshape({b * t, 24, 3, 3}), beta).view({b, t, 24, 3});
}

void BmlicapLoss::rotation_terms(const torch::Tensor& rotmats, const LossTargets& target,
                                 LossTerms& out) const {
  check_rotmats(rotmats, "predicted rotations");
  check_rotmats(target.rotmats, "target rotations");
  if (!rotmats.sizes().equals(target.rotmats.sizes()))
    throw InputError("BmlicapLoss: rotation shapes differ");
  const double per_frame = static_cast<double>(rotmats.size(0) * rotmats.size(1) * 24);
  if (options_.theta == ThetaLoss::kRotmat) {
    out.theta = point_sum((rotmats - target.rotmats).pow(2), options_.theta_norm, 2) / per_frame;
  } else {
    out.theta = point_sum((matrix_to_axis_angle(rotmats) - matrix_to_axis_angle(target.rotmats)).pow(2),
                          options_.theta_norm, 1) /
                per_frame;
  }
  torch::Tensor want = target.fk_joints;
  if (!want.defined()) {
    torch::NoGradGuard no_grad;
    want = fk(target.rotmats, target.betas);
  } else if (want.dim() != 4 || want.size(0) != rotmats.size(0) || want.size(1) != rotmats.size(1) ||
             want.size(2) != 24 || want.size(3) != 3) {
    throw InputError("BmlicapLoss: FK target joints must be (B, T, 24, 3)");
  }
  out.fk = point_sum((fk(rotmats, target.betas) - want).pow(2), options_.fk_norm, 1) / per_frame;
  out.total = options_.w_motion * out.motion + options_.w_theta * out.theta + options_.w_fk * out.fk;
}

LossTerms BmlicapLoss::operator()(const std::vector<torch::Tensor>& levels, const torch::Tensor& rotmats,
                                  const LossTargets& target) const {
  LossTerms out;
  out.motion = motion_loss(levels, target.levels, options_.mask_end_handles, options_.motion_norm);
  rotation_terms(rotmats, target, out);
  return out;
}

LossTerms BmlicapLoss::joints(const torch::Tensor& joints, const torch::Tensor& target_joints,
                              const torch::Tensor& rotmats, const LossTargets& target) const {
  if (joints.dim() != 4 || joints.size(3) != 3 || !joints.sizes().equals(target_joints.sizes()))
    throw InputError("BmlicapLoss: joints and their targets must both be (B, T, K, 3)");
  LossTerms out;
  out.motion = point_sum((joints - target_joints).pow(2), options_.motion_norm, 1) /
               static_cast<double>(joints.size(0) * joints.size(1) * joints.size(2));
  rotation_terms(rotmats, target, out);
  return out;
}

}  // namespace bml::capture_torch
