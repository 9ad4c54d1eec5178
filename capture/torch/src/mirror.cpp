#include "bml/capture_torch/mirror.hpp"

#include <Eigen/Geometry>
#include <bml/bodies/frames.hpp>
#include <bml/bodies/skeleton.hpp>
#include <bml/core/error.hpp>

namespace bml::capture_torch {
namespace {

torch::Tensor swap_sides(const torch::Tensor& x) {
  std::vector<int64_t> idx(bodies::kMirroredJoint.begin(), bodies::kMirroredJoint.end());
  return x.index_select(2, torch::tensor(idx, torch::kLong).to(x.device()));
}

void check_frames(const torch::Tensor& x, const torch::Tensor& reflections, const char* what) {
  if (reflections.dim() != 4 || x.dim() < 4 || x.size(0) != reflections.size(0) ||
      x.size(1) != reflections.size(1))
    throw InputError(std::string(what) + ": needs (B, T, ...) values and (B, T, 3, 3) reflections");
}

}  // namespace

torch::Tensor frame_reflections(const std::vector<const capture::Window*>& windows) {
  if (windows.empty()) throw InputError("frame_reflections: no windows");
  const int64_t b = static_cast<int64_t>(windows.size()), t = windows.front()->frames;
  auto out = torch::zeros({b, t, 3, 3}, torch::kDouble);
  auto acc = out.accessor<double, 4>();
  const Eigen::Matrix3d flip_y = Eigen::Vector3d(1, -1, 1).asDiagonal();
  for (int64_t k = 0; k < b; ++k) {
    const capture::Window& w = *windows[static_cast<size_t>(k)];
    if (w.frames != t) throw InputError("frame_reflections: windows of different lengths");
    for (int64_t f = 0; f < t; ++f) {
      const double yaw = w.canonical_azimuth ? 0.0 : capture::view_yaw(&w.offset.at(static_cast<size_t>(f) * 3));
      const Eigen::Matrix3d rz = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      const Eigen::Matrix3d s = rz * flip_y * rz.transpose();
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) acc[k][f][i][j] = s(i, j);
    }
  }
  return out;
}

torch::Tensor mirror_points(const torch::Tensor& points, const torch::Tensor& reflections) {
  check_frames(points, reflections, "mirror_points");
  return torch::einsum("btij,btkj->btki", {reflections.to(points.options()), points});
}

torch::Tensor mirror_joints(const torch::Tensor& joints, const torch::Tensor& reflections) {
  return swap_sides(mirror_points(joints, reflections));
}

torch::Tensor mirror_levels(const torch::Tensor& levels, const torch::Tensor& reflections) {
  if (levels.dim() != 4 || levels.size(3) != 9 || reflections.dim() != 4 || levels.size(0) != reflections.size(0))
    throw InputError("mirror_levels: needs levels (B, M, K, 9) and (B, T, 3, 3) reflections");
  const auto s = reflections.select(1, 0).to(levels.options());
  const auto points = levels.reshape({levels.size(0), levels.size(1), levels.size(2), 3, 3});
  return swap_sides(torch::einsum("bij,bmkpj->bmkpi", {s, points}).reshape(levels.sizes()));
}

torch::Tensor mirror_rotmats(const torch::Tensor& rotmats, const torch::Tensor& reflections) {
  check_frames(rotmats, reflections, "mirror_rotmats");
  if (rotmats.dim() != 5 || rotmats.size(2) != bodies::kNumJoints)
    throw InputError("mirror_rotmats: rotations must be (B, T, 24, 3, 3)");
  // The body's own left-right reflection (SMPL +X is the subject's left), and the sensor's
  // reflection in the sensor-aligned body frame: R_wb^T S R_wb.
  const auto opts = rotmats.options();
  const auto m = torch::diag(torch::tensor({-1.0, 1.0, 1.0}, torch::kDouble)).to(opts);
  Eigen::Matrix3d rwb = bodies::body_to_world_rotation();
  torch::Tensor r_wb = torch::zeros({3, 3}, torch::kDouble);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r_wb[i][j] = rwb(i, j);
  r_wb = r_wb.to(opts);
  const auto s_body = r_wb.transpose(0, 1).matmul(reflections.to(opts)).matmul(r_wb);  // (B, T, 3, 3)
  const auto root = s_body.matmul(rotmats.select(2, 0)).matmul(m).unsqueeze(2);
  const auto rest = m.matmul(rotmats.narrow(2, 1, rotmats.size(2) - 1)).matmul(m);
  return swap_sides(torch::cat({root, rest}, 2));
}

}  // namespace bml::capture_torch
