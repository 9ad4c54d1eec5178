#include "bml/bodies_torch/torch_body.hpp"

#include <string>
#include <vector>

#include "bml/core/error.hpp"

namespace bml::bodies {
namespace {

torch::Tensor from_eigen(const Eigen::MatrixXd& m, torch::Dtype dtype, torch::Device device) {
  // Eigen is column-major: copy into a row-major tensor.
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> r = m;
  return torch::from_blob(const_cast<double*>(r.data()), {r.rows(), r.cols()}, torch::kFloat64)
      .clone()
      .to(device, dtype);
}

void require(bool ok, const std::string& what) {
  if (!ok) throw InputError("torch body: " + what);
}

}  // namespace

torch::Tensor axis_angle_to_rotmat(const torch::Tensor& axis_angle) {
  const auto shape = axis_angle.sizes().vec();
  require(!shape.empty() && shape.back() == 3, "axis-angle tensor must end in 3");
  const torch::Tensor aa = axis_angle.reshape({-1, 3});
  const torch::Tensor t2 = (aa * aa).sum(-1, true);
  // Taylor branches near zero keep values and gradients finite.
  const torch::Tensor small = t2 < 1e-8;
  const torch::Tensor t = torch::sqrt(torch::where(small, torch::ones_like(t2), t2));
  const torch::Tensor a = torch::where(small, 1 - t2 / 6, torch::sin(t) / t);
  const torch::Tensor b = torch::where(small, 0.5 - t2 / 24, (1 - torch::cos(t)) / (t * t));
  const torch::Tensor x = aa.select(1, 0), y = aa.select(1, 1), z = aa.select(1, 2);
  const torch::Tensor zero = torch::zeros_like(x);
  const torch::Tensor k = torch::stack({zero, -z, y, z, zero, -x, -y, x, zero}, 1).reshape({-1, 3, 3});
  const torch::Tensor eye = torch::eye(3, aa.options()).expand_as(k);
  const torch::Tensor r = eye + a.unsqueeze(-1) * k + b.unsqueeze(-1) * torch::matmul(k, k);
  std::vector<int64_t> out(shape.begin(), shape.end() - 1);
  out.push_back(3);
  out.push_back(3);
  return r.reshape(out);
}

TorchBody::TorchBody(const BodyModel& body, torch::Dtype dtype, torch::Device device) {
  const LbsModel& m = body.lbs();
  const int64_t nv = m.num_vertices();
  v_template_ = from_eigen(m.v_template, dtype, device);
  shapedirs_ = m.num_betas() > 0 ? from_eigen(m.shapedirs, dtype, device).reshape({nv, 3, m.num_betas()})
                                 : torch::zeros({nv, 3, 0}, torch::TensorOptions(dtype).device(device));
  if (m.posedirs.size() > 0) posedirs_ = from_eigen(m.posedirs, dtype, device).t().contiguous();
  regressor_ = from_eigen(Eigen::MatrixXd(m.joint_regressor), dtype, device);
  weights_ = from_eigen(Eigen::MatrixXd(m.weights), dtype, device);
}

torch::Tensor TorchBody::shaped(const torch::Tensor& betas) const {
  require(betas.dim() == 2, "betas must be (B, nb)");
  const int64_t nb = betas.size(1);
  require(nb <= num_betas(),
          "betas have " + std::to_string(nb) + " coefficients, the body has " + std::to_string(num_betas()));
  const torch::Tensor dirs = shapedirs_.narrow(2, 0, nb);
  return v_template_.unsqueeze(0) + torch::einsum("bl,vcl->bvc", {betas, dirs});
}

torch::Tensor TorchBody::rest_joints(const torch::Tensor& betas) const {
  return torch::einsum("jv,bvc->bjc", {regressor_, shaped(betas)});
}

torch::Tensor TorchBody::chain(const torch::Tensor& rotmats, const torch::Tensor& rest) const {
  require(rotmats.dim() == 4 && rotmats.size(1) == kNumJoints && rotmats.size(2) == 3 && rotmats.size(3) == 3,
          "rotation matrices must be (B, 24, 3, 3)");
  const int64_t b = rotmats.size(0);
  const torch::Tensor bottom = torch::tensor({0.0, 0.0, 0.0, 1.0}, rotmats.options()).expand({b, 1, 4});
  std::vector<torch::Tensor> g(kNumJoints);
  for (int k = 0; k < kNumJoints; ++k) {
    const int p = kParents[size_t(k)];
    const torch::Tensor offset = p < 0 ? rest.select(1, k) : rest.select(1, k) - rest.select(1, p);
    const torch::Tensor local =
        torch::cat({torch::cat({rotmats.select(1, k), offset.unsqueeze(-1)}, 2), bottom}, 1);
    g[size_t(k)] = p < 0 ? local : torch::matmul(g[size_t(p)], local);
  }
  return torch::stack(g, 1);
}

torch::Tensor TorchBody::joints(const torch::Tensor& rotmats, const torch::Tensor& betas,
                                const torch::Tensor& trans) const {
  const torch::Tensor g = chain(rotmats, rest_joints(betas));
  torch::Tensor j = g.narrow(3, 3, 1).narrow(2, 0, 3).squeeze(-1);
  if (trans.defined()) j = j + trans.unsqueeze(1);
  return j;
}

TorchPosed TorchBody::forward(const torch::Tensor& rotmats, const torch::Tensor& betas,
                              const torch::Tensor& trans) const {
  const torch::Tensor v_shaped = shaped(betas);
  const torch::Tensor rest = torch::einsum("jv,bvc->bjc", {regressor_, v_shaped});
  const torch::Tensor g = chain(rotmats, rest);
  const int64_t b = rotmats.size(0), nv = num_vertices();

  // Pose blend shapes from (R_k - I), joints 1..23.
  torch::Tensor v_posed = v_shaped;
  if (posedirs_.defined()) {
    const torch::Tensor eye = torch::eye(3, rotmats.options());
    const torch::Tensor feat = (rotmats.narrow(1, 1, kNumJoints - 1) - eye).reshape({b, -1});
    v_posed = v_posed + torch::matmul(feat, posedirs_).reshape({b, nv, 3});
  }
  // A_k = G_k [I | -J_k], blended per vertex by the skin weights.
  const torch::Tensor rot = g.narrow(2, 0, 3).narrow(3, 0, 3);
  const torch::Tensor tr =
      g.narrow(2, 0, 3).narrow(3, 3, 1).squeeze(-1) - torch::matmul(rot, rest.unsqueeze(-1)).squeeze(-1);
  const torch::Tensor a = torch::cat({rot, tr.unsqueeze(-1)}, 3).reshape({b, kNumJoints, 12});
  const torch::Tensor t = torch::matmul(weights_, a).reshape({b, nv, 3, 4});
  torch::Tensor v = torch::matmul(t.narrow(3, 0, 3), v_posed.unsqueeze(-1)).squeeze(-1) + t.select(3, 3);
  torch::Tensor j = g.narrow(2, 0, 3).select(3, 3);
  if (trans.defined()) {
    v = v + trans.unsqueeze(1);
    j = j + trans.unsqueeze(1);
  }
  return {v, j};
}

TorchPosed TorchBody::forward_axis_angle(const torch::Tensor& poses, const torch::Tensor& betas,
                                         const torch::Tensor& trans) const {
  require(poses.numel() % (3 * kNumJoints) == 0 && poses.size(0) * 3 * kNumJoints == poses.numel(),
          "axis-angle poses must be (B, 72) or (B, 24, 3)");
  const torch::Tensor r = axis_angle_to_rotmat(poses.reshape({poses.size(0), kNumJoints, 3}));
  return forward(r, betas, trans);
}

torch::Tensor TorchBody::regress(const torch::Tensor& vertices) const {
  return torch::einsum("jv,bvc->bjc", {regressor_, vertices});
}

}  // namespace bml::bodies
