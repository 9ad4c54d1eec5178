#pragma once
// Batched, differentiable FK and LBS in LibTorch for any BodyModel (open body,
// official SMPL, MakeHuman), matching the Eigen Skinner to 1e-5 m. The capture
// pipeline uses it for L_FK and MPVPE. Shapes: B = batch, V = vertices.
#include <torch/torch.h>

#include "bml/bodies/body_model.hpp"

namespace bml::bodies {

// Rodrigues' formula on (..., 3) axis-angle tensors -> (..., 3, 3); smooth at zero.
torch::Tensor axis_angle_to_rotmat(const torch::Tensor& axis_angle);

struct TorchPosed {
  torch::Tensor vertices;  // (B, V, 3)
  torch::Tensor joints;    // (B, 24, 3), forward-kinematics joints
};

class TorchBody {
 public:
  // Copies the model's arrays into tensors of `dtype` on `device`.
  explicit TorchBody(const BodyModel& body, torch::Dtype dtype = torch::kFloat32,
                     torch::Device device = torch::kCPU);

  int num_vertices() const { return int(v_template_.size(0)); }
  int num_betas() const { return int(shapedirs_.size(2)); }

  // Rest joints (B, 24, 3) for betas (B, nb) (nb <= num_betas; missing ones are zero).
  torch::Tensor rest_joints(const torch::Tensor& betas) const;
  // Posed joints only (cheaper, for L_FK): rotmats (B, 24, 3, 3), betas (B, nb), trans (B, 3) or undefined.
  torch::Tensor joints(const torch::Tensor& rotmats, const torch::Tensor& betas,
                       const torch::Tensor& trans = {}) const;
  // The full mesh and joints from rotation matrices (B, 24, 3, 3).
  TorchPosed forward(const torch::Tensor& rotmats, const torch::Tensor& betas,
                     const torch::Tensor& trans = {}) const;
  // The same from axis-angle poses (B, 72) or (B, 24, 3).
  TorchPosed forward_axis_angle(const torch::Tensor& poses, const torch::Tensor& betas,
                                const torch::Tensor& trans = {}) const;
  // The joint regressor applied to meshes (B, V, 3) -> (B, 24, 3).
  torch::Tensor regress(const torch::Tensor& vertices) const;

 private:
  torch::Tensor shaped(const torch::Tensor& betas) const;
  // World transforms (B, 24, 4, 4) and rest joints from rotmats and shaped vertices.
  torch::Tensor chain(const torch::Tensor& rotmats, const torch::Tensor& rest_joints) const;

  torch::Tensor v_template_;  // (V, 3)
  torch::Tensor shapedirs_;   // (V, 3, nb)
  torch::Tensor posedirs_;    // (207, 3V) or undefined
  torch::Tensor regressor_;   // (24, V)
  torch::Tensor weights_;     // (V, 24)
};

}  // namespace bml::bodies
