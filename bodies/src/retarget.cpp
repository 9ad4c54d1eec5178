#include "bml/bodies/retarget.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>

#include "bml/core/error.hpp"

namespace bml::bodies {
namespace {

// Joint-name maps in SMPL order; "A|B" accepts either name.
constexpr std::array<std::string_view, kNumJoints> kCmuMotionBuilder = {
    "Hips",        "LeftUpLeg",    "RightUpLeg",    "LowerBack", "LeftLeg",        "RightLeg",
    "Spine",       "LeftFoot",     "RightFoot",     "Spine1",    "LeftToeBase",    "RightToeBase",
    "Neck1",       "LeftShoulder", "RightShoulder", "Head",      "LeftArm",        "RightArm",
    "LeftForeArm", "RightForeArm", "LeftHand",      "RightHand", "LeftFingerBase", "RightFingerBase"};
constexpr std::array<std::string_view, kNumJoints> kCmu3dsMax = {
    "Hips",      "LeftHip",    "RightHip",    "lowerback",  "LeftKnee",     "RightKnee",
    "Chest",     "LeftAnkle",  "RightAnkle",  "Chest2",     "LeftToe",      "RightToe",
    "Neck",      "LeftCollar", "RightCollar", "Head",       "LeftShoulder", "RightShoulder",
    "LeftElbow", "RightElbow", "LeftWrist",   "RightWrist", "lhand",        "rhand"};
constexpr std::array<std::string_view, kNumJoints> kLafanMixamo = {"Hips",
                                                                   "LeftUpLeg",
                                                                   "RightUpLeg",
                                                                   "Spine",
                                                                   "LeftLeg",
                                                                   "RightLeg",
                                                                   "Spine1",
                                                                   "LeftFoot",
                                                                   "RightFoot",
                                                                   "Spine2",
                                                                   "LeftToe|LeftToeBase",
                                                                   "RightToe|RightToeBase",
                                                                   "Neck",
                                                                   "LeftShoulder",
                                                                   "RightShoulder",
                                                                   "Head",
                                                                   "LeftArm",
                                                                   "RightArm",
                                                                   "LeftForeArm",
                                                                   "RightForeArm",
                                                                   "LeftHand",
                                                                   "RightHand",
                                                                   "",
                                                                   ""};
constexpr std::array<std::string_view, kNumJoints> kBandaiNamco = {
    "Hips",       "UpperLeg_L", "UpperLeg_R", "Spine",  "LowerLeg_L", "LowerLeg_R",
    "Chest",      "Foot_L",     "Foot_R",     "",       "Toes_L",     "Toes_R",
    "Neck",       "Shoulder_L", "Shoulder_R", "Head",   "UpperArm_L", "UpperArm_R",
    "LowerArm_L", "LowerArm_R", "Hand_L",     "Hand_R", "",           ""};
constexpr std::array<std::string_view, kNumJoints> k100Style = {"Hips",
                                                                "LeftHip",
                                                                "RightHip",
                                                                "Chest",
                                                                "LeftKnee",
                                                                "RightKnee",
                                                                "Chest2",
                                                                "LeftAnkle",
                                                                "RightAnkle",
                                                                "Chest4|Chest3",
                                                                "LeftToe",
                                                                "RightToe",
                                                                "Neck",
                                                                "LeftCollar",
                                                                "RightCollar",
                                                                "Head",
                                                                "LeftShoulder",
                                                                "RightShoulder",
                                                                "LeftElbow",
                                                                "RightElbow",
                                                                "LeftWrist",
                                                                "RightWrist",
                                                                "",
                                                                ""};

constexpr SkeletonStyle kStyles[] = {SkeletonStyle::kCmuMotionBuilder, SkeletonStyle::kCmu3dsMax,
                                     SkeletonStyle::kLafanMixamo, SkeletonStyle::kBandaiNamco,
                                     SkeletonStyle::k100Style};

// The SMPL joint whose direction from joint k defines k's bone (-1: none).
constexpr std::array<int, kNumJoints> kBoneChild = {-1, 4,  5,  6,  7,  8,  9,  10, 11, 12, -1, -1,
                                                    15, 16, 17, -1, 18, 19, 20, 21, 22, 23, -1, -1};

constexpr int kPelvis = 0, kLeftHip = 1, kRightHip = 2, kLeftKnee = 4, kLeftAnkle = 7, kHead = 15,
              kLeftShoulder = 16, kRightShoulder = 17, kLeftElbow = 18, kRightElbow = 19, kRightKnee = 5,
              kRightAnkle = 8, kLeftFoot = 10, kRightFoot = 11;
// Joints every style must provide.
constexpr int kRequired[] = {kPelvis,       kLeftHip,       kRightHip,  kLeftKnee,  kRightKnee,
                             kLeftAnkle,    kRightAnkle,    kLeftFoot,  kRightFoot, kHead,
                             kLeftShoulder, kRightShoulder, kLeftElbow, kRightElbow};

std::string lower_base_name(std::string_view name) {
  const size_t colon = name.rfind(':');
  if (colon != std::string_view::npos) name.remove_prefix(colon + 1);
  std::string s(name);
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Index of the BVH joint matching "A|B" alternatives, or -1.
int resolve(const BvhMotion& m, std::string_view spec) {
  while (!spec.empty()) {
    const size_t bar = spec.find('|');
    const std::string want = lower_base_name(spec.substr(0, bar));
    for (size_t j = 0; j < m.joints.size(); ++j)
      if (lower_base_name(m.joints[j].name) == want) return static_cast<int>(j);
    if (bar == std::string_view::npos) break;
    spec.remove_prefix(bar + 1);
  }
  return -1;
}

std::array<int, kNumJoints> resolve_all(const BvhMotion& m, SkeletonStyle style) {
  std::array<int, kNumJoints> src{};
  const auto& names = joint_name_map(style);
  for (int k = 0; k < kNumJoints; ++k) src[k] = names[k].empty() ? -1 : resolve(m, names[k]);
  return src;
}

// Signed unit axis nearest to v.
Eigen::Vector3d snap_axis(const Eigen::Vector3d& v, int exclude, int& axis) {
  axis = -1;
  for (int i = 0; i < 3; ++i)
    if (i != exclude && (axis < 0 || std::fabs(v[i]) > std::fabs(v[axis]))) axis = i;
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  a[axis] = v[axis] >= 0 ? 1.0 : -1.0;
  return a;
}

struct UnitChoice {
  const char* name;
  double metres;
};
constexpr UnitChoice kUnits[] = {
    {"m", 1.0}, {"cm", 0.01}, {"mm", 0.001}, {"inch", 0.0254}, {"cmu", 0.0254 / 0.45}};

// The unit making the rest skeleton's height closest to 1.7 m (log scale).
UnitChoice detect_unit(double height) {
  UnitChoice best = kUnits[0];
  double best_err = 1e300;
  for (const UnitChoice& u : kUnits) {
    const double err = std::fabs(std::log(height * u.metres / 1.7));
    if (err < best_err) {
      best_err = err;
      best = u;
    }
  }
  return best;
}

Eigen::Vector3d unit_or_zero(const Eigen::Vector3d& v) {
  const double n = v.norm();
  return n > 1e-9 ? Eigen::Vector3d(v / n) : Eigen::Vector3d::Zero();
}

}  // namespace

std::string_view style_name(SkeletonStyle style) {
  switch (style) {
    case SkeletonStyle::kCmuMotionBuilder:
      return "cmu-motionbuilder";
    case SkeletonStyle::kCmu3dsMax:
      return "cmu-3dsmax";
    case SkeletonStyle::kLafanMixamo:
      return "lafan1-mixamo";
    case SkeletonStyle::kBandaiNamco:
      return "bandai-namco";
    case SkeletonStyle::k100Style:
      return "100style";
  }
  return "?";
}

const std::array<std::string_view, kNumJoints>& joint_name_map(SkeletonStyle style) {
  switch (style) {
    case SkeletonStyle::kCmuMotionBuilder:
      return kCmuMotionBuilder;
    case SkeletonStyle::kCmu3dsMax:
      return kCmu3dsMax;
    case SkeletonStyle::kLafanMixamo:
      return kLafanMixamo;
    case SkeletonStyle::kBandaiNamco:
      return kBandaiNamco;
    case SkeletonStyle::k100Style:
      return k100Style;
  }
  return kCmuMotionBuilder;
}

SkeletonStyle detect_style(const BvhMotion& motion) {
  // The style with every mapped name present; most names wins, then list order.
  int best = -1, best_score = -1, partial = 0, partial_score = -1;
  for (int s = 0; s < static_cast<int>(std::size(kStyles)); ++s) {
    const auto& names = joint_name_map(kStyles[s]);
    const auto src = resolve_all(motion, kStyles[s]);
    int found = 0, wanted = 0;
    for (int k = 0; k < kNumJoints; ++k) {
      wanted += !names[k].empty();
      found += src[k] >= 0;
    }
    if (found == wanted && found > best_score) {
      best = s;
      best_score = found;
    }
    if (found > partial_score) {
      partial = s;
      partial_score = found;
    }
  }
  if (best >= 0) return kStyles[best];
  // Accept the closest style if it has the joints retargeting cannot do without.
  const auto src = resolve_all(motion, kStyles[partial]);
  std::string missing;
  for (int k : kRequired)
    if (src[k] < 0)
      missing += (missing.empty() ? "" : ", ") + std::string(joint_name_map(kStyles[partial])[k]);
  if (!missing.empty())
    throw InputError(motion.origin + ": skeleton matches no known naming style (closest: " +
                     std::string(style_name(kStyles[partial])) + ", missing " + missing + ")");
  return kStyles[partial];
}

RetargetResult retarget(const BvhMotion& motion, const RetargetOptions& options) {
  RetargetResult result;
  RetargetReport& rep = result.report;
  rep.style = detect_style(motion);
  const std::array<int, kNumJoints> src = resolve_all(motion, rep.style);
  const Joints& rest = options.rest_joints;

  // Axes of the file from its rest skeleton: up = pelvis -> head, left = right hip -> left hip.
  const BvhPose rest_pose = motion.pose(-1);
  const Eigen::Vector3d up_raw = rest_pose.position[src[kHead]] - rest_pose.position[src[kPelvis]];
  const Eigen::Vector3d left_raw = rest_pose.position[src[kLeftHip]] - rest_pose.position[src[kRightHip]];
  int up_axis = 0, left_axis = 0;
  const Eigen::Vector3d up = snap_axis(up_raw, -1, up_axis);
  const Eigen::Vector3d left = snap_axis(left_raw, up_axis, left_axis);
  if (up_raw.norm() < 1e-9 || std::fabs(up_raw[up_axis]) < 0.7 * up_raw.norm())
    throw InputError(motion.origin + ": cannot tell the up axis of the rest skeleton");
  rep.axes.row(0) = left.transpose();
  rep.axes.row(1) = up.transpose();
  rep.axes.row(2) = left.cross(up).transpose();
  const Eigen::Matrix3d& C = rep.axes;

  // Units from the rest height (joints and end sites).
  double lo = 1e300, hi = -1e300;
  for (size_t j = 0; j < motion.joints.size(); ++j) {
    const double h = up.dot(rest_pose.position[j]);
    lo = std::min(lo, h);
    hi = std::max(hi, h);
    if (motion.joints[j].has_end_site) {
      const double e = up.dot(rest_pose.position[j] + rest_pose.rotation[j] * motion.joints[j].end_site);
      lo = std::min(lo, e);
      hi = std::max(hi, e);
    }
  }
  if (!(hi - lo > 0)) throw InputError(motion.origin + ": rest skeleton has no height");
  if (options.unit_m > 0) {
    rep.unit_m = options.unit_m;
    rep.unit_name = "given";
  } else {
    const UnitChoice u = detect_unit(hi - lo);
    rep.unit_m = u.metres;
    rep.unit_name = u.name;
  }
  rep.height_m = (hi - lo) * rep.unit_m;
  auto aligned = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d { return rep.unit_m * (C * p); };

  // T-pose reference: per SMPL joint, the swing from the source rest bone to SMPL's T-pose bone.
  std::array<Eigen::Matrix3d, kNumJoints> swing_inv;
  for (int k = 0; k < kNumJoints; ++k) {
    swing_inv[k].setIdentity();
    if (src[k] < 0) continue;
    int c = kBoneChild[k];
    while (c >= 0 && src[c] < 0) c = kBoneChild[c];
    if (c < 0) continue;
    const Eigen::Vector3d d_src =
        unit_or_zero(aligned(rest_pose.position[src[c]] - rest_pose.position[src[k]]));
    const Eigen::Vector3d d_smpl = unit_or_zero((rest.row(c) - rest.row(k)).transpose());
    if (d_src.isZero() || d_smpl.isZero()) continue;
    swing_inv[k] = Eigen::Quaterniond::FromTwoVectors(d_src, d_smpl).toRotationMatrix().transpose();
  }

  // Root trajectory scale: SMPL leg length over the source's.
  auto leg = [&](auto pos) {
    return (pos(kLeftHip) - pos(kLeftKnee)).norm() + (pos(kLeftKnee) - pos(kLeftAnkle)).norm();
  };
  const double src_leg = leg([&](int k) { return aligned(rest_pose.position[src[k]]); });
  const double smpl_leg = leg([&](int k) { return Eigen::Vector3d(rest.row(k).transpose()); });
  if (!(src_leg > 1e-6)) throw InputError(motion.origin + ": rest skeleton has zero-length legs");
  rep.trajectory_scale = smpl_leg / src_leg;

  // An added T-pose first frame: arms sideways and legs straight down.
  int first = 0;
  if (motion.num_frames() > 1 && !options.keep_tpose_frame) {
    const BvhPose p0 = motion.pose(0);
    auto dir = [&](int a, int b) { return unit_or_zero(C * (p0.position[src[b]] - p0.position[src[a]])); };
    const double cos_arm = std::cos(20.0 * M_PI / 180.0), cos_leg = std::cos(12.0 * M_PI / 180.0);
    const bool tpose = dir(kLeftShoulder, kLeftElbow).x() > cos_arm &&
                       -dir(kRightShoulder, kRightElbow).x() > cos_arm &&
                       -dir(kLeftHip, kLeftKnee).y() > cos_leg && -dir(kRightHip, kRightKnee).y() > cos_leg;
    if (tpose) {
      first = 1;
      rep.dropped_tpose_frame = true;
    }
  }

  // Rotation transfer frame by frame.
  MotionClip& clip = result.clip;
  clip.name = std::filesystem::path(motion.origin).stem().string();
  // Frame times are often printed rounded (.0083333 for 120 fps): snap near-integer rates.
  clip.fps = 1.0 / motion.frame_time;
  if (std::fabs(clip.fps - std::round(clip.fps)) < 0.01) clip.fps = std::round(clip.fps);
  const int frames = motion.num_frames() - first;
  clip.poses.resize(frames, 3 * kNumJoints);
  clip.trans.resize(frames, 3);
  for (int t = 0; t < frames; ++t) {
    const BvhPose p = motion.pose(t + first);
    std::array<Eigen::Matrix3d, kNumJoints> global;
    for (int k = 0; k < kNumJoints; ++k) {
      if (src[k] >= 0)
        global[k] = C * p.rotation[src[k]] * C.transpose() * swing_inv[k];
      else
        global[k] = k == 0 ? Eigen::Matrix3d::Identity() : global[kParents[k]];
      const Eigen::Matrix3d local = k == 0 ? global[k] : global[kParents[k]].transpose() * global[k];
      clip.poses.row(t).segment<3>(3 * k) = matrix_to_axis_angle(local).transpose();
    }
    const Eigen::Vector3d pelvis = rep.trajectory_scale * aligned(p.position[src[kPelvis]]);
    clip.trans.row(t) = (pelvis - rest.row(kPelvis).transpose()).transpose();
  }

  // Feet: per frame, move the root vertically so that the lowest sole is as high above the
  // ground as the source's (scaled); differing limb proportions would otherwise make feet
  // float or sink. Then the 5th percentile of the source's lowest sole becomes y = 0.
  const auto joints = clip_joints(clip, rest);
  const Eigen::MatrixX2d soles = sole_heights(joints, foot_clearance(rest, options.foot_joint_height));
  Joints src_rest = Joints::Zero();
  for (int k : {kLeftAnkle, kRightAnkle, kLeftFoot, kRightFoot})
    src_rest.row(k) = (rep.trajectory_scale * aligned(rest_pose.position[src[k]])).transpose();
  const FootClearance src_clearance = foot_clearance(src_rest);
  std::vector<double> src_lowest(frames);
  for (int t = 0; t < frames; ++t) {
    const BvhPose p = motion.pose(t + first);
    std::vector<Joints> one(1, Joints::Zero());
    for (int k : {kLeftAnkle, kRightAnkle, kLeftFoot, kRightFoot})
      one[0].row(k) = (rep.trajectory_scale * aligned(p.position[src[k]])).transpose();
    src_lowest[t] = sole_heights(one, src_clearance).minCoeff();
    clip.trans(t, 1) += src_lowest[t] - soles.row(t).minCoeff();
  }
  std::nth_element(src_lowest.begin(), src_lowest.begin() + frames / 20, src_lowest.end());
  clip.trans.col(1).array() -= src_lowest[frames / 20];

  validate_clip(clip, motion.origin);
  if (options.fps > 0) clip = resample(clip, options.fps);
  return result;
}

RetargetResult load_bvh_motion(const std::filesystem::path& path, const RetargetOptions& options) {
  return retarget(load_bvh(path), options);
}

}  // namespace bml::bodies
