#pragma once
// Point-cloud ops of the PointNet++ encoder (method doc §10): farthest-point sampling, ball query
// and differentiable gathers. FPS and ball query return int64 indices; on CPU tensors they run as
// pointer loops parallel over clouds, on any other device as pure tensor ops (same results).
#include <torch/torch.h>

namespace bml::capture_torch {

// FPS on clouds (B, N, 3) -> (B, S) indices. Starts at index 0 with dist = 1e10; each step keeps
// min(dist, |x - x_last|^2) and takes the first argmax. With `skip_near_origin` (the
// pointnet2_ops quirk) points with |x|^2 <= 1e-3 are never chosen after index 0.
torch::Tensor farthest_point_sample(const torch::Tensor& xyz, int64_t npoint, bool skip_near_origin = true);
// Ball query: for centres (B, S, 3) in clouds (B, N, 3), the first `nsample` indices in index
// order with d^2 < r^2 (strict) -> (B, S, nsample). Unused slots hold the first hit; a ball
// without any hit is all zeros.
torch::Tensor ball_query(const torch::Tensor& xyz, const torch::Tensor& centers, double radius,
                         int64_t nsample);

// The two implementations, callable explicitly (the loops need CPU tensors).
torch::Tensor farthest_point_sample_loop(const torch::Tensor& xyz, int64_t npoint, bool skip_near_origin);
torch::Tensor farthest_point_sample_tensor(const torch::Tensor& xyz, int64_t npoint, bool skip_near_origin);
torch::Tensor ball_query_loop(const torch::Tensor& xyz, const torch::Tensor& centers, double radius,
                              int64_t nsample);
torch::Tensor ball_query_tensor(const torch::Tensor& xyz, const torch::Tensor& centers, double radius,
                                int64_t nsample);

// values (B, N, C) at idx (B, S) -> (B, S, C); differentiable in `values`.
torch::Tensor gather_points(const torch::Tensor& values, const torch::Tensor& idx);
// values (B, N, C) at idx (B, S, k) -> (B, S, k, C); differentiable in `values`.
torch::Tensor group_points(const torch::Tensor& values, const torch::Tensor& idx);

}  // namespace bml::capture_torch
