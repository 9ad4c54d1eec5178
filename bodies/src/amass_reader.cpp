#include <Eigen/Geometry>
#include <cmath>

#include "bml/bodies/amass.hpp"
#include "bml/core/error.hpp"
#include "bml/core/npy.hpp"

namespace bml::bodies {
namespace {

constexpr int kBodyPoseDims = 66;  // 22 joints shared by SMPL, SMPL-H and SMPL-X

}  // namespace

MotionClip load_amass(const std::filesystem::path& path, const AmassOptions& options) {
  const std::string file = path.string();
  const npy::Archive a = npy::load_npz(path);

  // Arrays and their shapes.
  const npy::Array& poses = npy::require(a, "poses", file);
  const npy::Array& trans = npy::require(a, "trans", file);
  if (poses.shape.size() != 2)
    throw InputError(poses.origin + ": poses must be 2-D (T, 72|156|165), found " + poses.shape_str());
  const size_t frames = poses.shape[0], width = poses.shape[1];
  if (width != 72 && width != 156 && width != 165)
    throw InputError(poses.origin + ": poses has " + std::to_string(width) +
                     " columns; expected 72 (SMPL), 156 (SMPL-H) or 165 (SMPL-X)");
  if (frames < 1) throw InputError(poses.origin + ": no frames");
  trans.require_shape({static_cast<long>(frames), 3});
  const auto fps_it = a.count("mocap_framerate") ? a.find("mocap_framerate") : a.find("mocap_frame_rate");
  if (fps_it == a.end()) throw InputError(file + ": missing array 'mocap_framerate'");
  if (fps_it->second.size() != 1)
    throw InputError(fps_it->second.origin + ": expected a scalar, found shape " +
                     fps_it->second.shape_str());

  MotionClip clip;
  clip.name = path.stem().string();
  clip.fps = fps_it->second.as_double()[0];
  const std::vector<double> p = poses.as_double();
  const std::vector<double> tr = trans.as_double();
  clip.poses.setZero(static_cast<Eigen::Index>(frames), 3 * kNumJoints);
  clip.trans.resize(static_cast<Eigen::Index>(frames), 3);
  const int keep = width == 72 ? 72 : kBodyPoseDims;
  for (size_t t = 0; t < frames; ++t) {
    for (int c = 0; c < keep; ++c) clip.poses(static_cast<Eigen::Index>(t), c) = p[t * width + c];
    for (int c = 0; c < 3; ++c) clip.trans(static_cast<Eigen::Index>(t), c) = tr[t * 3 + c];
  }
  if (a.count("betas")) {
    const npy::Array& b = a.at("betas");
    if (b.shape.size() != 1 || b.shape[0] < 1 || b.shape[0] > 400)
      throw InputError(b.origin + ": betas must be 1-D with 1 to 400 entries, found " + b.shape_str());
    const std::vector<double> v = b.as_double();
    clip.betas = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  }
  validate_clip(clip, file);

  // Z-up world to the Y-up body frame: x stays, y_new = z, z_new = -y (about the pelvis).
  if (options.z_up) {
    Eigen::Matrix3d c;
    c << 1, 0, 0, 0, 0, 1, 0, -1, 0;
    const Eigen::Vector3d j0 = options.rest_joints.row(0).transpose();
    for (Eigen::Index t = 0; t < clip.poses.rows(); ++t) {
      const Eigen::Matrix3d root = c * axis_angle_to_matrix(clip.poses.row(t).head<3>().transpose());
      clip.poses.row(t).head<3>() = matrix_to_axis_angle(root).transpose();
      clip.trans.row(t) = (c * (clip.trans.row(t).transpose() + j0) - j0).transpose();
    }
  }
  if (options.fps > 0) clip = resample(clip, options.fps);
  return clip;
}

void save_smpl_npz(const std::filesystem::path& path, const MotionClip& clip, const Joints& rest_joints) {
  const size_t t = static_cast<size_t>(clip.frames());
  npy::Archive a;
  std::vector<double> poses(t * 72), trans(t * 3), joints(t * 72);
  const std::vector<Joints> j = clip_joints(clip, rest_joints);
  for (size_t i = 0; i < t; ++i)
    for (int c = 0; c < 72; ++c) {
      poses[i * 72 + c] = clip.poses(static_cast<Eigen::Index>(i), c);
      joints[i * 72 + c] = j[i](c / 3, c % 3);
      if (c < 3) trans[i * 3 + c] = clip.trans(static_cast<Eigen::Index>(i), c);
    }
  std::vector<double> betas(std::max<Eigen::Index>(10, clip.betas.size()), 0.0);
  for (Eigen::Index i = 0; i < clip.betas.size(); ++i) betas[static_cast<size_t>(i)] = clip.betas[i];
  a["poses"] = npy::Array::from_double({t, 72}, poses);
  a["trans"] = npy::Array::from_double({t, 3}, trans);
  a["joints"] = npy::Array::from_double({t, 24, 3}, joints);
  a["betas"] = npy::Array::from_double({betas.size()}, betas);
  a["fps"] = npy::Array::from_double({}, {clip.fps});
  a["mocap_framerate"] = npy::Array::from_double({}, {clip.fps});
  npy::save_npz(path, a);
}

}  // namespace bml::bodies
