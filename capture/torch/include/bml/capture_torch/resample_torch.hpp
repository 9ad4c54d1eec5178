#pragma once
// Resample in LibTorch (method doc §6): the fixed subdivision map W applied batched and
// differentiably to level tensors (B, M_c, K, 9) -> (B, M_f, K, 9), channels [J, C_in, C_out].
#include <torch/torch.h>

#include <Eigen/Core>

namespace bml::capture_torch {

// W as a tensor of `dtype` (float by default; double for gradient checks).
torch::Tensor to_tensor(const Eigen::MatrixXd& matrix, torch::Dtype dtype = torch::kFloat);

// Applies W (3 M_f x 3 M_c) to points (B, M_c, K, 9); the result is (B, M_f, K, 9).
torch::Tensor apply_resample(const torch::Tensor& w, const torch::Tensor& levels);

// [J, C_in - J, C_out - J] -> [J, C_in, C_out] on (..., 9) tensors, and back.
torch::Tensor offsets_to_points(const torch::Tensor& levels);
torch::Tensor points_to_offsets(const torch::Tensor& levels);

// Resample as a module: W registered as a buffer so it follows .to(device, dtype).
class ResampleImpl : public torch::nn::Module {
 public:
  ResampleImpl(const Eigen::VectorXd& coarse_knots, const Eigen::VectorXd& target_knots,
               torch::Dtype dtype = torch::kFloat);
  explicit ResampleImpl(const Eigen::MatrixXd& w, torch::Dtype dtype = torch::kFloat);
  torch::Tensor forward(const torch::Tensor& levels);
  const torch::Tensor& matrix() const { return w_; }

 private:
  torch::Tensor w_;
};
TORCH_MODULE(Resample);

}  // namespace bml::capture_torch
