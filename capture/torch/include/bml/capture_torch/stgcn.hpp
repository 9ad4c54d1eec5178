#pragma once
// The STGCN IK solver of LiDARCap (method doc §9) and the rotation conversions around it.
// Layout inside the network is (N, C, T, V); inputs and outputs are (B, T, V, C).
#include <torch/torch.h>

#include <vector>

namespace bml::capture_torch {

// Column: LiDARCap/SPIN, x.view(3, 2) (a1 = x[0,2,4], a2 = x[1,3,5]), b1 b2 b3 as columns.
// Row: pytorch3d/LiveHPS, a1 = x[0:3], a2 = x[3:6], b1 b2 b3 as rows.
enum class Rot6dConvention { kColumn, kRow };

// (..., 6) -> (..., 3, 3) by Gram-Schmidt; the result is a rotation (orthonormal, det +1).
torch::Tensor rot6d_to_matrix(const torch::Tensor& x, Rot6dConvention convention = Rot6dConvention::kColumn);
// The inverse on rotations: (..., 3, 3) -> (..., 6).
torch::Tensor matrix_to_rot6d(const torch::Tensor& r, Rot6dConvention convention = Rot6dConvention::kColumn);
// (..., 3, 3) -> axis-angle (..., 3) with angle in [0, pi], through a Shepperd-style quaternion
// (largest-component branch) and atan2, so it stays accurate near 0 and near pi.
torch::Tensor matrix_to_axis_angle(const torch::Tensor& r);

// The SMPL kinematic tree (24 joints, parent -1 for the pelvis).
const std::vector<int>& smpl_parents();

// kTreeDepth (doc §9, default): A_1 holds the hop-1 entries whose j is the child of i, A_2 those
// whose j is the parent. kLidarcapCode reproduces LiDARCap's graph code, whose distance to the
// centre saturates at inf beyond one hop: pairs with both nodes >= 2 hops from the centre count
// as "same distance" and land in A_1 in both directions, so A_2 keeps only edges next to the centre.
enum class SpatialPartition { kTreeDepth, kLidarcapCode };

// ST-GCN "spatial" partition with max_hop 1 and centre 0: (3, V, V) = [self, closer-or-equal,
// further], entries of the column-normalised adjacency AD[j, i] = A[j, i] / sum_j A[j, i].
torch::Tensor spatial_adjacency(const std::vector<int>& parents = smpl_parents(),
                                SpatialPartition partition = SpatialPartition::kTreeDepth);

// One ST-GCN block: graph conv (Conv 1x1 to 3 C_out, einsum with A * importance), then
// BN-ReLU-Conv(5x1)-BN-Dropout, plus an optional Conv 1x1 + BN residual, then ReLU.
class StGcnBlockImpl : public torch::nn::Module {
 public:
  StGcnBlockImpl(int64_t in_channels, int64_t out_channels, int64_t partitions, int64_t joints,
                 int64_t temporal_kernel, double dropout, bool residual);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& adjacency);

 private:
  int64_t partitions_, out_;
  torch::nn::Conv2d gcn_{nullptr};
  torch::nn::Sequential tcn_{nullptr};
  torch::nn::Sequential residual_{nullptr};
  torch::Tensor importance_;
};
TORCH_MODULE(StGcnBlock);

struct StgcnOptions {
  int64_t joints = 24;
  int64_t features = 1024;  // per-frame feature appended to every joint's xyz
  std::vector<int64_t> channels = {256, 128, 64};
  std::vector<double> dropout = {0.0, 0.5, 0.5};
  int64_t temporal_kernel = 5;
  SpatialPartition partition = SpatialPartition::kTreeDepth;
};

class StgcnIkImpl : public torch::nn::Module {
 public:
  explicit StgcnIkImpl(StgcnOptions options = {});
  // joints (B, T, V, 3), feature (B, T, F) -> 6D rotations (B, T, V, 6).
  torch::Tensor forward(const torch::Tensor& joints, const torch::Tensor& feature);
  const StgcnOptions& options() const { return options_; }

 private:
  StgcnOptions options_;
  torch::Tensor adjacency_;
  torch::nn::BatchNorm1d data_bn_{nullptr};
  std::vector<StGcnBlock> blocks_;
  torch::nn::Conv2d out_{nullptr};
};
TORCH_MODULE(StgcnIk);

}  // namespace bml::capture_torch
