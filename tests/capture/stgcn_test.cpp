#include "bml/capture_torch/stgcn.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "bml/bodies_torch/torch_body.hpp"
#include "bml/core/error.hpp"

namespace bml::capture_torch {
namespace {

void expect_rotations(const torch::Tensor& r, double tol) {
  const auto eye = torch::eye(3, r.options()).expand_as(r);
  EXPECT_LT((torch::matmul(r.transpose(-1, -2), r) - eye).abs().max().item<double>(), tol);
  EXPECT_LT((torch::det(r) - 1).abs().max().item<double>(), tol);
}

TEST(Stgcn, SixDToMatrixGivesRotationsInBothConventions) {
  torch::manual_seed(0);
  const auto x = torch::randn({50, 6}, torch::kDouble);
  const auto col = rot6d_to_matrix(x, Rot6dConvention::kColumn);
  const auto rowm = rot6d_to_matrix(x, Rot6dConvention::kRow);
  expect_rotations(col, 1e-12);
  expect_rotations(rowm, 1e-12);
  // Column form reads a1 from elements 0, 2, 4: its first column is n(x[0, 2, 4]).
  const auto a1 = torch::stack({x.select(1, 0), x.select(1, 2), x.select(1, 4)}, 1);
  EXPECT_TRUE(torch::allclose(col.select(2, 0), a1 / a1.norm(2, 1, true), 1e-12, 1e-12));
  // Row form reads a1 = x[0:3] into the first row.
  const auto r1 = x.narrow(1, 0, 3);
  EXPECT_TRUE(torch::allclose(rowm.select(1, 0), r1 / r1.norm(2, 1, true), 1e-12, 1e-12));
  // The two are transposes of each other once the 6 numbers are reordered.
  const auto reordered = torch::stack(
      {x.select(1, 0), x.select(1, 3), x.select(1, 1), x.select(1, 4), x.select(1, 2), x.select(1, 5)}, 1);
  EXPECT_TRUE(torch::allclose(rot6d_to_matrix(reordered, Rot6dConvention::kColumn), rowm.transpose(1, 2),
                              1e-12, 1e-12));
  for (auto c : {Rot6dConvention::kColumn, Rot6dConvention::kRow}) {
    EXPECT_TRUE(torch::allclose(rot6d_to_matrix(matrix_to_rot6d(col, c), c), col, 1e-12, 1e-12));
  }
  expect_rotations(rot6d_to_matrix(torch::randn({4, 3, 6})), 1e-5);  // float, batched
  EXPECT_THROW(rot6d_to_matrix(torch::randn({4, 5})), InputError);
}

TEST(Stgcn, AxisAngleRoundTripIncludingNearZeroAndPi) {
  torch::manual_seed(1);
  auto axis = torch::randn({400, 3}, torch::kDouble);
  axis = axis / axis.norm(2, 1, true);
  auto angle = torch::rand({400, 1}, torch::kDouble) * (M_PI - 1e-3);
  const std::vector<double> special{0.0, 1e-12, 1e-8, 1e-5, 1e-3, M_PI - 1e-3, M_PI - 1e-6, M_PI - 1e-9};
  for (size_t i = 0; i < special.size(); ++i) angle[static_cast<int64_t>(i)][0] = special[i];
  const auto aa = axis * angle;
  const auto r = bodies::axis_angle_to_rotmat(aa);
  const auto back = matrix_to_axis_angle(r);
  ASSERT_EQ(back.sizes(), aa.sizes());
  EXPECT_TRUE(torch::isfinite(back).all().item<bool>());
  // Away from pi the vector itself comes back; near pi the sign is ambiguous, so compare rotations.
  const auto regular = torch::arange(0, 5, torch::kLong);
  EXPECT_LT((back.index_select(0, regular) - aa.index_select(0, regular)).abs().max().item<double>(), 1e-12);
  const auto rest = torch::arange(8, 400, torch::kLong);
  EXPECT_LT((back.index_select(0, rest) - aa.index_select(0, rest)).abs().max().item<double>(), 1e-9);
  EXPECT_LT((bodies::axis_angle_to_rotmat(back) - r).abs().max().item<double>(), 1e-9);
  EXPECT_LE(back.norm(2, 1).max().item<double>(), M_PI + 1e-12);
  // Exactly pi about x: R = diag(1, -1, -1).
  const auto flip = torch::diag(torch::tensor({1.0, -1.0, -1.0}, torch::kDouble));
  const auto aa_pi = matrix_to_axis_angle(flip);
  EXPECT_NEAR(aa_pi[0].item<double>() * (aa_pi[0].item<double>() < 0 ? -1 : 1), M_PI, 1e-12);
  EXPECT_NEAR(aa_pi[1].item<double>(), 0.0, 1e-12);
  EXPECT_NEAR(aa_pi[2].item<double>(), 0.0, 1e-12);
  // Float and gradients stay finite at the identity.
  auto eye = torch::eye(3).unsqueeze(0).repeat({2, 1, 1}).requires_grad_(true);
  matrix_to_axis_angle(eye).sum().backward();
  EXPECT_TRUE(torch::isfinite(eye.grad()).all().item<bool>());
}

TEST(Stgcn, SpatialPartitionOfTheSmplTree) {
  const auto& parents = smpl_parents();
  for (auto partition : {SpatialPartition::kTreeDepth, SpatialPartition::kLidarcapCode}) {
    const auto a = spatial_adjacency(parents, partition);
    ASSERT_EQ(a.sizes(), (std::vector<int64_t>{3, 24, 24}));
    // The three parts add up to the column-normalised adjacency with self links.
    EXPECT_TRUE(torch::allclose(a.sum(0).sum(0), torch::ones({24}), 1e-6, 1e-6));
    EXPECT_TRUE(torch::allclose(a[0], torch::diag(torch::diag(a.sum(0))), 0, 0));
  }
  const auto a = spatial_adjacency(parents, SpatialPartition::kTreeDepth);
  // Neck (12) has children 15 and parent 9; its column counts 1 self + 2 neighbours = 1/3 each.
  EXPECT_FLOAT_EQ(a[1][15][12].item<float>(), 1.0f / 3.0f);  // j = 15 is the child of i = 12
  EXPECT_FLOAT_EQ(a[2][9][12].item<float>(), 1.0f / 3.0f);   // j = 9 is the parent of i = 12
  EXPECT_FLOAT_EQ(a[1][9][12].item<float>(), 0.0f);
  EXPECT_EQ((a[1] > 0).sum().item<int64_t>(), 23);
  EXPECT_EQ((a[2] > 0).sum().item<int64_t>(), 23);
  // LiDARCap's saturated hop distance puts both directions of deep edges into A_1.
  const auto code = spatial_adjacency(parents, SpatialPartition::kLidarcapCode);
  EXPECT_GT(code[1][9][12].item<float>(), 0.0f);
  EXPECT_GT(code[2][0][1].item<float>(), 0.0f);  // the pelvis above the hip is still "further"
  EXPECT_EQ((code[2] > 0).sum().item<int64_t>(), 3 + 3);
}

TEST(Stgcn, IkShapesAndGradients) {
  at::set_num_threads(2);
  torch::manual_seed(2);
  StgcnOptions o;
  o.features = 16;
  StgcnIk ik(o);
  auto joints = torch::randn({2, 8, 24, 3}, torch::requires_grad());
  const auto feature = torch::randn({2, 8, 16});
  const auto out = ik->forward(joints, feature);
  ASSERT_EQ(out.sizes(), (std::vector<int64_t>{2, 8, 24, 6}));
  out.pow(2).sum().backward();
  EXPECT_GT(joints.grad().abs().sum().item<double>(), 0.0);
  for (const auto& p : ik->named_parameters()) {
    ASSERT_TRUE(p.value().grad().defined()) << p.key();
    EXPECT_GT(p.value().grad().abs().sum().item<double>(), 0.0) << p.key();
  }
  // The default solver takes 1027 input channels and has Conv2d(64, 6) at the end.
  StgcnIk full;
  const auto params = full->named_parameters();
  EXPECT_EQ(params["block_1.gcn.weight"].sizes(), (std::vector<int64_t>{768, 1027, 1, 1}));
  EXPECT_EQ(params["out.weight"].sizes(), (std::vector<int64_t>{6, 64, 1, 1}));
  EXPECT_EQ(params["block_2.edge_importance"].sizes(), (std::vector<int64_t>{3, 24, 24}));
  EXPECT_FALSE(params.contains("block_1.residual.0.weight"));
  EXPECT_TRUE(params.contains("block_2.residual.0.weight"));
  EXPECT_THROW(ik->forward(joints, torch::randn({2, 7, 16})), InputError);
}

}  // namespace
}  // namespace bml::capture_torch
