#include "bml/bodies_torch/torch_body.hpp"

#include <gtest/gtest.h>

#include "bml/bodies/shape_space.hpp"
#include "bml/core/rng.hpp"

namespace bml::bodies {
namespace {

struct Batch {
  std::vector<Eigen::VectorXd> betas;
  std::vector<Pose> poses;
  std::vector<Eigen::Vector3d> trans;
};

Batch random_batch(int n) {
  Batch b;
  for (int i = 0; i < n; ++i) {
    Stream s(21, uint64_t(i), "torch");
    b.betas.push_back(sample_beta(s));
    Pose p;
    for (int k = 0; k < p.size(); ++k) p[k] = s.normal(0, 0.5);
    if (i == 0) p.setZero();
    b.poses.push_back(p);
    b.trans.emplace_back(s.normal(), s.normal(), s.normal());
  }
  return b;
}

torch::Tensor stack(const std::vector<Eigen::VectorXd>& xs) {
  std::vector<torch::Tensor> t;
  for (const auto& x : xs)
    t.push_back(torch::from_blob(const_cast<double*>(x.data()), {x.size()}, torch::kFloat64).clone());
  return torch::stack(t);
}

// Largest distance between the Torch and Eigen results over the batch.
double max_error(const TorchBody& tb, torch::Dtype dtype, const Batch& b) {
  std::vector<Eigen::VectorXd> poses, trans;
  for (const auto& p : b.poses) poses.emplace_back(p);
  for (const auto& t : b.trans) trans.emplace_back(t);
  const TorchPosed out =
      tb.forward_axis_angle(stack(poses).to(dtype), stack(b.betas).to(dtype), stack(trans).to(dtype));
  const auto body = open_body();
  double err = 0;
  for (size_t i = 0; i < b.poses.size(); ++i) {
    const PosedBody ref = body->pose(b.betas[i], b.poses[i], b.trans[i]);
    const torch::Tensor v = out.vertices[long(i)].to(torch::kFloat64).contiguous();
    const torch::Tensor j = out.joints[long(i)].to(torch::kFloat64).contiguous();
    const Eigen::Map<const Vertices> tv(v.data_ptr<double>(), v.size(0), 3);
    const Eigen::Map<const Joints> tj(j.data_ptr<double>());
    err = std::max(err, (tv - ref.vertices).rowwise().norm().maxCoeff());
    err = std::max(err, (tj - ref.joints).rowwise().norm().maxCoeff());
  }
  return err;
}

TEST(TorchBody, MatchesEigenLbsTo1e5Metres) {
  const Batch b = random_batch(4);
  EXPECT_LT(max_error(TorchBody(*open_body(), torch::kFloat64), torch::kFloat64, b), 1e-9);
  EXPECT_LT(max_error(TorchBody(*open_body(), torch::kFloat32), torch::kFloat32, b), 1e-5);
}

TEST(TorchBody, JointsOnlyPathEqualsTheFullPass) {
  const TorchBody tb(*open_body(), torch::kFloat64);
  const torch::Tensor aa = torch::randn({3, 24, 3}, torch::kFloat64) * 0.3;
  const torch::Tensor betas = torch::randn({3, 5}, torch::kFloat64);
  const torch::Tensor r = axis_angle_to_rotmat(aa);
  const TorchPosed full = tb.forward(r, betas);
  EXPECT_LT((tb.joints(r, betas) - full.joints).abs().max().item<double>(), 1e-12);
  EXPECT_EQ(full.vertices.size(1), open_body()->num_vertices());
}

TEST(TorchBody, IsDifferentiableWithCorrectGradients) {
  const TorchBody tb(*open_body(), torch::kFloat64);
  torch::Tensor aa = (torch::randn({2, 72}, torch::kFloat64) * 0.3).requires_grad_(true);
  aa.data()[0].narrow(0, 9, 3).zero_();  // a zero rotation exercises the Taylor branch
  torch::Tensor betas = torch::randn({2, kNumBetas}, torch::kFloat64).requires_grad_(true);
  const auto loss = [&](const torch::Tensor& a, const torch::Tensor& b) {
    const TorchPosed out = tb.forward_axis_angle(a, b);
    return out.vertices.pow(2).sum() + out.joints.pow(2).sum();
  };
  loss(aa, betas).backward();
  ASSERT_TRUE(torch::isfinite(aa.grad()).all().item<bool>());
  ASSERT_TRUE(torch::isfinite(betas.grad()).all().item<bool>());
  // Central differences on a few coordinates.
  torch::NoGradGuard no_grad;
  for (int idx : {1, 10, 50, 70}) {
    const double h = 1e-6;
    torch::Tensor p = aa.detach().clone(), m = aa.detach().clone();
    p[0][idx] += h;
    m[0][idx] -= h;
    const double fd = (loss(p, betas).item<double>() - loss(m, betas).item<double>()) / (2 * h);
    EXPECT_NEAR(aa.grad()[0][idx].item<double>(), fd, 1e-4 * std::max(1.0, std::abs(fd))) << idx;
  }
  for (int idx : {0, 4}) {
    const double h = 1e-6;
    torch::Tensor p = betas.detach().clone(), m = betas.detach().clone();
    p[1][idx] += h;
    m[1][idx] -= h;
    const double fd = (loss(aa, p).item<double>() - loss(aa, m).item<double>()) / (2 * h);
    EXPECT_NEAR(betas.grad()[1][idx].item<double>(), fd, 1e-4 * std::max(1.0, std::abs(fd))) << idx;
  }
}

TEST(TorchBody, RodriguesMatchesEigen) {
  const torch::Tensor aa = torch::randn({16, 3}, torch::kFloat64);
  const torch::Tensor r = axis_angle_to_rotmat(aa).contiguous();
  for (int i = 0; i < 16; ++i) {
    const Eigen::Vector3d a(aa[i][0].item<double>(), aa[i][1].item<double>(), aa[i][2].item<double>());
    const Eigen::Matrix3d e = axis_angle_to_matrix(a);
    for (int x = 0; x < 3; ++x)
      for (int y = 0; y < 3; ++y) EXPECT_NEAR(r[i][x][y].item<double>(), e(x, y), 1e-12);
  }
}

}  // namespace
}  // namespace bml::bodies
