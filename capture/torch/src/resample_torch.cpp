#include "bml/capture_torch/resample_torch.hpp"

#include <stdexcept>
#include <string>

#include "bml/capture/resample.hpp"

namespace bml::capture_torch {

torch::Tensor to_tensor(const Eigen::MatrixXd& matrix, torch::Dtype dtype) {
  // Eigen is column-major: copy through a row-major buffer.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = matrix;
  auto t = torch::from_blob(rows.data(), {rows.rows(), rows.cols()}, torch::kDouble);
  return t.clone().to(dtype);
}

torch::Tensor apply_resample(const torch::Tensor& w, const torch::Tensor& levels) {
  if (levels.dim() != 4 || levels.size(3) != 9 || levels.size(1) * 3 != w.size(1)) {
    throw std::invalid_argument("apply_resample: levels must be (B, " + std::to_string(w.size(1) / 3) +
                                ", K, 9), got " + std::to_string(levels.dim()) + "-d tensor");
  }
  const int64_t b = levels.size(0), m = levels.size(1), k = levels.size(2);
  const int64_t mf = w.size(0) / 3;
  // (B,M,K,9) -> (B,M,K,3,3) -> (B,M,3,K,3) -> (B,3M,K,3), point index 3i + c.
  auto x = levels.reshape({b, m, k, 3, 3}).permute({0, 1, 3, 2, 4}).reshape({b, 3 * m, k, 3});
  auto y = torch::einsum("fc,bckd->bfkd", {w.to(levels.dtype()), x});
  return y.reshape({b, mf, 3, k, 3}).permute({0, 1, 3, 2, 4}).reshape({b, mf, k, 9});
}

torch::Tensor offsets_to_points(const torch::Tensor& levels) {
  auto j = levels.narrow(-1, 0, 3);
  return torch::cat({j, levels.narrow(-1, 3, 3) + j, levels.narrow(-1, 6, 3) + j}, -1);
}

torch::Tensor points_to_offsets(const torch::Tensor& levels) {
  auto j = levels.narrow(-1, 0, 3);
  return torch::cat({j, levels.narrow(-1, 3, 3) - j, levels.narrow(-1, 6, 3) - j}, -1);
}

ResampleImpl::ResampleImpl(const Eigen::VectorXd& coarse_knots, const Eigen::VectorXd& target_knots,
                           torch::Dtype dtype)
    : ResampleImpl(capture::resample_matrix(coarse_knots, target_knots), dtype) {}

ResampleImpl::ResampleImpl(const Eigen::MatrixXd& w, torch::Dtype dtype) {
  w_ = register_buffer("w", to_tensor(w, dtype));
}

torch::Tensor ResampleImpl::forward(const torch::Tensor& levels) {
  return apply_resample(w_, levels);
}

}  // namespace bml::capture_torch
