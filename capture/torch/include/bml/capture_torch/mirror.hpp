#pragma once
// Left-right mirroring of windows about the vertical plane through the sensor and each frame's
// subject, for the flip test of inference (train.infer_flip). A LiDAR scan mirrored about a
// plane through the sensor is the scan of the mirrored body, so the network's prediction for the
// mirrored points, mirrored back, is a second estimate of the same pose. Every function is its
// own inverse.
#include <torch/torch.h>

#include <bml/capture/window_dataset.hpp>
#include <vector>

namespace bml::capture_torch {

// Per frame of each window (B, T, 3, 3, double): the reflection of the centred (and, with
// canonical_azimuth, turned) sensor frame about the vertical plane through the sensor and the
// frame's offset; y = 0 for a canonical window.
torch::Tensor frame_reflections(const std::vector<const capture::Window*>& windows);

// Points or joints (B, T, K, 3) reflected; joints also swap sides (SMPL's left and right).
torch::Tensor mirror_points(const torch::Tensor& points, const torch::Tensor& reflections);
torch::Tensor mirror_joints(const torch::Tensor& joints, const torch::Tensor& reflections);
// SMPL rotations (B, T, 24, 3, 3), the root in the sensor-aligned body frame: the rotations of
// the mirrored body, which pose it as the mirror image of the given one.
torch::Tensor mirror_rotmats(const torch::Tensor& rotmats, const torch::Tensor& reflections);
// Motion-level targets (B, M, K, 9): three points or offsets per joint, reflected by each window's
// first-frame reflection (one plane per window: canonical_azimuth), sides swapped.
torch::Tensor mirror_levels(const torch::Tensor& levels, const torch::Tensor& reflections);

}  // namespace bml::capture_torch
