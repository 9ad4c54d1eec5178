#include "bml/capture_torch/stgcn.hpp"

#include <limits>
#include <string>
#include <utility>

#include "bml/core/error.hpp"

namespace bml::capture_torch {

namespace nn = torch::nn;
namespace F = torch::nn::functional;

namespace {

torch::Tensor normalized(const torch::Tensor& v) {
  return F::normalize(v, F::NormalizeFuncOptions().dim(-1).eps(1e-12));
}

}  // namespace

torch::Tensor rot6d_to_matrix(const torch::Tensor& x, Rot6dConvention convention) {
  if (x.dim() < 1 || x.size(-1) != 6) throw InputError("rot6d_to_matrix: last dimension must be 6");
  torch::Tensor a1, a2;
  if (convention == Rot6dConvention::kColumn) {
    auto pairs = x.unflatten(-1, {3, 2});
    a1 = pairs.select(-1, 0);
    a2 = pairs.select(-1, 1);
  } else {
    a1 = x.narrow(-1, 0, 3);
    a2 = x.narrow(-1, 3, 3);
  }
  auto b1 = normalized(a1);
  auto b2 = normalized(a2 - (b1 * a2).sum(-1, true) * b1);
  auto b3 = torch::cross(b1, b2, -1);
  return torch::stack({b1, b2, b3}, convention == Rot6dConvention::kColumn ? -1 : -2);
}

torch::Tensor matrix_to_rot6d(const torch::Tensor& r, Rot6dConvention convention) {
  if (r.dim() < 2 || r.size(-1) != 3 || r.size(-2) != 3)
    throw InputError("matrix_to_rot6d: needs (..., 3, 3)");
  auto sizes = r.sizes().vec();
  sizes.resize(sizes.size() - 2);
  sizes.push_back(6);
  if (convention == Rot6dConvention::kColumn) return r.narrow(-1, 0, 2).reshape(sizes);
  return r.narrow(-2, 0, 2).reshape(sizes);
}

torch::Tensor matrix_to_axis_angle(const torch::Tensor& r) {
  if (r.dim() < 2 || r.size(-1) != 3 || r.size(-2) != 3) {
    throw InputError("matrix_to_axis_angle: needs (..., 3, 3)");
  }
  auto m = [&](int i, int j) { return r.select(-2, i).select(-1, j); };
  const auto m00 = m(0, 0), m11 = m(1, 1), m22 = m(2, 2);
  // 4 q_c^2 for each component c = w, x, y, z; the largest |q_c| gives the best-conditioned branch.
  auto sq =
      torch::stack({1 + m00 + m11 + m22, 1 + m00 - m11 - m22, 1 - m00 + m11 - m22, 1 - m00 - m11 + m22}, -1);
  auto q_abs = torch::where(sq > 0, torch::sqrt(sq.clamp_min(1e-30)), torch::zeros_like(sq));
  const auto a = m(2, 1) - m(1, 2), b = m(0, 2) - m(2, 0), c = m(1, 0) - m(0, 1);
  const auto d = m(1, 0) + m(0, 1), e = m(0, 2) + m(2, 0), f = m(1, 2) + m(2, 1);
  const auto q0 = q_abs.select(-1, 0), q1 = q_abs.select(-1, 1), q2 = q_abs.select(-1, 2),
             q3 = q_abs.select(-1, 3);
  // Row c: the quaternion (w, x, y, z) scaled by 4 q_c; dividing by 4 |q_c| leaves q up to sign.
  auto candidates = torch::stack({torch::stack({q0 * q0, a, b, c}, -1), torch::stack({a, q1 * q1, d, e}, -1),
                                  torch::stack({b, d, q2 * q2, f}, -1), torch::stack({c, e, f, q3 * q3}, -1)},
                                 -2);
  candidates = candidates / (2.0 * q_abs.clamp_min(0.1)).unsqueeze(-1);
  auto index_sizes = candidates.sizes().vec();
  index_sizes[index_sizes.size() - 2] = 1;
  const auto best = q_abs.argmax(-1, true).unsqueeze(-1).expand(index_sizes);
  auto q = candidates.gather(-2, best).squeeze(-2);
  q = q / q.norm(2, -1, true);
  // Canonical sign w >= 0 keeps the angle in [0, pi].
  q = torch::where(q.narrow(-1, 0, 1) < 0, -q, q);
  const auto w = q.select(-1, 0);
  const auto v = q.narrow(-1, 1, 3);
  const auto s = v.norm(2, -1);
  const auto half = torch::atan2(s, w);
  // angle / sin(half) for a unit quaternion, with its series 2 (1 + half^2 / 6) for tiny angles.
  const auto small = half < 1e-4;
  const auto safe_s = torch::where(small, torch::ones_like(s), s);
  const auto factor = torch::where(small, 2.0 * (1.0 + half * half / 6.0), 2.0 * half / safe_s);
  return v * factor.unsqueeze(-1);
}

const std::vector<int>& smpl_parents() {
  static const std::vector<int> parents = {-1, 0, 0, 0,  1,  2,  3,  4,  5,  6,  7,  8,
                                           9,  9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21};
  return parents;
}

torch::Tensor spatial_adjacency(const std::vector<int>& parents, SpatialPartition partition) {
  const int64_t v = static_cast<int64_t>(parents.size());
  if (v < 1 || parents[0] != -1) throw InputError("spatial_adjacency: joint 0 must be the root");
  std::vector<double> depth(static_cast<size_t>(v), 0.0);
  auto adj = torch::eye(v, torch::kDouble);
  for (int64_t j = 1; j < v; ++j) {
    const int p = parents[static_cast<size_t>(j)];
    if (p < 0 || p >= j) throw InputError("spatial_adjacency: parents must precede their children");
    depth[static_cast<size_t>(j)] = depth[static_cast<size_t>(p)] + 1.0;
    adj[j][p] = 1.0;
    adj[p][j] = 1.0;
  }
  // Distance to the centre as the graph code sees it (saturating beyond max_hop for the LiDARCap code).
  std::vector<double> hop(depth);
  if (partition == SpatialPartition::kLidarcapCode) {
    for (double& h : hop) {
      if (h > 1.0) h = std::numeric_limits<double>::infinity();
    }
  }
  const auto ad = adj / adj.sum(0, true);
  auto a = torch::zeros({3, v, v}, torch::kDouble);
  auto acc = ad.accessor<double, 2>();
  for (int64_t i = 0; i < v; ++i) {
    for (int64_t j = 0; j < v; ++j) {
      if (acc[j][i] == 0.0) continue;
      const double hj = hop[static_cast<size_t>(j)], hi = hop[static_cast<size_t>(i)];
      const int64_t k = i == j ? 0 : (hj >= hi ? 1 : 2);
      a[k][j][i] = acc[j][i];
    }
  }
  return a.to(torch::kFloat);
}

StGcnBlockImpl::StGcnBlockImpl(int64_t in_channels, int64_t out_channels, int64_t partitions, int64_t joints,
                               int64_t temporal_kernel, double dropout, bool residual)
    : partitions_(partitions), out_(out_channels) {
  if (temporal_kernel % 2 != 1) throw InputError("StGcnBlock: the temporal kernel must be odd");
  gcn_ = register_module("gcn", nn::Conv2d(in_channels, out_channels * partitions, 1));
  tcn_ = register_module(
      "tcn", nn::Sequential(nn::BatchNorm2d(out_channels), nn::ReLU(),
                            nn::Conv2d(nn::Conv2dOptions(out_channels, out_channels, {temporal_kernel, 1})
                                           .padding({(temporal_kernel - 1) / 2, 0})),
                            nn::BatchNorm2d(out_channels), nn::Dropout(dropout)));
  if (residual) {
    residual_ = register_module(
        "residual", nn::Sequential(nn::Conv2d(in_channels, out_channels, 1), nn::BatchNorm2d(out_channels)));
  }
  importance_ = register_parameter("edge_importance", torch::ones({partitions, joints, joints}));
}

torch::Tensor StGcnBlockImpl::forward(const torch::Tensor& x, const torch::Tensor& adjacency) {
  const int64_t n = x.size(0), t = x.size(2), v = x.size(3);
  auto y = gcn_->forward(x).view({n, partitions_, out_, t, v});
  y = torch::einsum("nkctv,kvw->nctw", {y, adjacency * importance_});
  y = tcn_->forward(y);
  if (residual_) y = y + residual_->forward(x);
  return torch::relu(y);
}

StgcnIkImpl::StgcnIkImpl(StgcnOptions options) : options_(std::move(options)) {
  const auto& o = options_;
  if (o.channels.empty() || o.channels.size() != o.dropout.size()) {
    throw InputError("StgcnIk: needs as many dropout rates as blocks");
  }
  std::vector<int> parents = smpl_parents();
  if (o.joints != static_cast<int64_t>(parents.size()))
    throw InputError("StgcnIk: the SMPL graph has 24 joints");
  adjacency_ = register_buffer("adjacency", spatial_adjacency(parents, o.partition));
  const int64_t in = 3 + o.features;
  data_bn_ = register_module("data_bn", nn::BatchNorm1d(in * o.joints));
  int64_t c = in;
  for (size_t i = 0; i < o.channels.size(); ++i) {
    blocks_.push_back(register_module(
        "block_" + std::to_string(i + 1),
        StGcnBlock(c, o.channels[i], 3, o.joints, o.temporal_kernel, o.dropout[i], /*residual=*/i > 0)));
    c = o.channels[i];
  }
  out_ = register_module("out", nn::Conv2d(c, 6, 1));
}

torch::Tensor StgcnIkImpl::forward(const torch::Tensor& joints, const torch::Tensor& feature) {
  const auto& o = options_;
  if (joints.dim() != 4 || joints.size(2) != o.joints || joints.size(3) != 3) {
    throw InputError("StgcnIk: joints must be (B, T, " + std::to_string(o.joints) + ", 3)");
  }
  const int64_t b = joints.size(0), t = joints.size(1), v = o.joints, c = 3 + o.features;
  if (feature.dim() != 3 || feature.size(0) != b || feature.size(1) != t || feature.size(2) != o.features) {
    throw InputError("StgcnIk: feature must be (B, T, " + std::to_string(o.features) + ")");
  }
  auto x = torch::cat({joints, feature.unsqueeze(2).expand({b, t, v, o.features})}, -1);  // (B, T, V, C)
  // data_bn over channel v * C + c.
  x = data_bn_->forward(x.permute({0, 2, 3, 1}).reshape({b, v * c, t}));
  x = x.reshape({b, v, c, t}).permute({0, 2, 3, 1});  // (N, C, T, V)
  for (auto& block : blocks_) x = block->forward(x, adjacency_);
  return out_->forward(x).permute({0, 2, 3, 1});
}

}  // namespace bml::capture_torch
