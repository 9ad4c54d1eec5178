#include "bml/bodies/retarget.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "bml/core/error.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace {

using namespace bml::bodies;

constexpr int kLeftHip = 1, kLeftKnee = 4, kLeftAnkle = 7, kLeftShoulder = 16, kLeftElbow = 18,
              kLeftWrist = 20, kRightKnee = 5, kRightAnkle = 8, kSpine1 = 3, kSpine2 = 6;

struct Case {
  const char* file;
  SkeletonStyle style;
  bool tpose_frame;
};
const Case kCases[] = {{"131_01.bvh", SkeletonStyle::kCmu3dsMax, false},
                       {"131_03.bvh", SkeletonStyle::kCmu3dsMax, false},
                       {"09_01.bvh", SkeletonStyle::kCmuMotionBuilder, true},
                       {"13_32.bvh", SkeletonStyle::kCmuMotionBuilder, true},
                       {"16_27.bvh", SkeletonStyle::kCmuMotionBuilder, true},
                       {"16_41.bvh", SkeletonStyle::kCmuMotionBuilder, true},
                       {"115_06.bvh", SkeletonStyle::kCmuMotionBuilder, true}};

// Angle in degrees between two directions.
double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

TEST(Retarget, RecognisesStylesUnitsAndTposeFrames) {
  BML_REQUIRE_SHARED(dir, "mocap/cmu");
  for (const Case& c : kCases) {
    SCOPED_TRACE(c.file);
    const BvhMotion bvh = load_bvh(dir / c.file);
    const RetargetResult r = retarget(bvh);
    EXPECT_EQ(r.report.style, c.style);
    EXPECT_EQ(r.report.unit_name, "cmu");
    EXPECT_EQ(r.report.dropped_tpose_frame, c.tpose_frame);
    EXPECT_EQ(r.clip.frames(), bvh.num_frames() - (c.tpose_frame ? 1 : 0));
    EXPECT_NEAR(r.clip.fps, 120.0, 0.01);
    EXPECT_TRUE(r.report.axes.isIdentity());  // CMU files are Y up, facing +Z
    EXPECT_GT(r.report.height_m, 1.2);
    EXPECT_LT(r.report.height_m, 2.0);
  }
}

TEST(Retarget, BonesFollowTheSourceAndKeepTheirLengths) {
  BML_REQUIRE_SHARED(dir, "mocap/cmu");
  const Joints rest = reference_rest_joints();
  struct Bone {
    int smpl_a, smpl_b;
    const char *mb_a, *mb_b, *max_a, *max_b;
  };
  const Bone bones[] = {{kLeftHip, kLeftKnee, "LeftUpLeg", "LeftLeg", "LeftHip", "LeftKnee"},
                        {kLeftKnee, kLeftAnkle, "LeftLeg", "LeftFoot", "LeftKnee", "LeftAnkle"},
                        {kLeftShoulder, kLeftElbow, "LeftArm", "LeftForeArm", "LeftShoulder", "LeftElbow"},
                        {kLeftElbow, kLeftWrist, "LeftForeArm", "LeftHand", "LeftElbow", "LeftWrist"},
                        {kSpine1, kSpine2, "LowerBack", "Spine", "lowerback", "Chest"}};
  for (const Case& c : kCases) {
    SCOPED_TRACE(c.file);
    const BvhMotion bvh = load_bvh(dir / c.file);
    const RetargetResult r = retarget(bvh);
    const auto joints = clip_joints(r.clip, rest);
    const int first = c.tpose_frame ? 1 : 0;
    for (const Bone& b : bones) {
      const bool mb = c.style == SkeletonStyle::kCmuMotionBuilder;
      const int sa = bvh.find(mb ? b.mb_a : b.max_a), sb = bvh.find(mb ? b.mb_b : b.max_b);
      ASSERT_GE(sa, 0);
      ASSERT_GE(sb, 0);
      const double rest_len = (rest.row(b.smpl_b) - rest.row(b.smpl_a)).norm();
      double sum_angle = 0.0, max_len_err = 0.0;
      for (int t = 0; t < r.clip.frames(); t += 7) {
        const auto p = bvh.pose(t + first);
        const Eigen::Vector3d src = p.position[sb] - p.position[sa];
        const Eigen::Vector3d dst = (joints[t].row(b.smpl_b) - joints[t].row(b.smpl_a)).transpose();
        sum_angle += angle_deg(src, dst);
        max_len_err = std::max(max_len_err, std::fabs(dst.norm() - rest_len));
      }
      const double mean_angle = sum_angle / ((r.clip.frames() + 6) / 7);
      EXPECT_LT(mean_angle, 2.0) << "bone " << b.smpl_a << "-" << b.smpl_b;
      EXPECT_LT(max_len_err, 1e-9);
    }
  }
}

TEST(Retarget, FeetContactTheGroundAndTheWalkGoesForward) {
  BML_REQUIRE_SHARED(dir, "mocap/cmu");
  const Joints rest = reference_rest_joints();
  for (const char* file : {"131_01.bvh", "16_27.bvh"}) {
    SCOPED_TRACE(file);
    const RetargetResult r = load_bvh_motion(dir / file);
    const auto joints = clip_joints(r.clip, rest);
    const auto soles = sole_heights(joints, foot_clearance(rest));
    // Some foot is within 4 cm of the ground in nearly every frame, none sinks below -4 cm.
    int grounded = 0;
    for (int t = 0; t < r.clip.frames(); ++t) grounded += soles.row(t).minCoeff() < 0.04;
    EXPECT_GT(grounded, 0.9 * r.clip.frames());
    EXPECT_GT(soles.minCoeff(), -0.04);

    // While moving (above 0.5 m/s), the pelvis travels the way the body faces (SMPL +Z
    // turned by the root) far more than against it (131_01 also steps back once).
    const int step = 12;
    double forward = 0.0, backward = 0.0;
    for (int t = step; t < r.clip.frames(); t += step) {
      Eigen::Vector3d v = (joints[t].row(0) - joints[t - step].row(0)).transpose();
      v.y() = 0;
      Eigen::Vector3d facing =
          axis_angle_to_matrix(r.clip.poses.row(t).head<3>().transpose()) * Eigen::Vector3d::UnitZ();
      facing.y() = 0;
      if (v.norm() < 0.5 * step / r.clip.fps) continue;
      const double along = v.dot(facing.normalized());
      (along > 0 ? forward : backward) += std::fabs(along);
    }
    EXPECT_GT(forward, 1.5);
    EXPECT_GT(forward, 4.0 * backward);
  }
}

TEST(Retarget, ResamplesToTheSensorRate) {
  BML_REQUIRE_SHARED(dir, "mocap/cmu");
  const BvhMotion bvh = load_bvh(dir / "16_27.bvh");
  const RetargetResult full = retarget(bvh);
  RetargetOptions o;
  o.fps = 10.0;
  const RetargetResult ten = retarget(bvh, o);
  EXPECT_EQ(ten.clip.fps, 10.0);
  EXPECT_EQ(ten.clip.frames(), 1 + static_cast<int>(std::floor(full.clip.duration() * 10 + 1e-9)));
  const Joints rest = reference_rest_joints();
  const auto a = clip_joints(full.clip, rest);
  const auto b = clip_joints(ten.clip, rest);
  for (int i = 0; i < ten.clip.frames(); ++i) EXPECT_LT((a[12 * i] - b[i]).cwiseAbs().maxCoeff(), 1e-9);
  // Halfway between frames, slerp stays between the neighbours.
  const MotionClip mid = resample(full.clip, 240.0);
  const auto m = clip_joints(mid, rest);
  for (int i = 1; i + 1 < full.clip.frames(); i += 17) {
    const double gap = (a[i] - a[i + 1]).rowwise().norm().maxCoeff();
    EXPECT_LE((m[2 * i + 1] - a[i]).rowwise().norm().maxCoeff(), gap + 1e-9);
  }
}

TEST(Retarget, RefusesUnknownSkeletons) {
  const std::string text =
      "HIERARCHY\nROOT Body\n{\n OFFSET 0 0 0\n CHANNELS 3 Xrotation Yrotation Zrotation\n"
      " End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.01\n0 0 0\n";
  try {
    retarget(parse_bvh(text, "blob.bvh"));
    FAIL() << "no error";
  } catch (const bml::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("blob.bvh: skeleton matches no known naming style"),
              std::string::npos)
        << e.what();
  }
}

TEST(Retarget, MapsEveryStyleOntoRequiredJoints) {
  for (auto style : {SkeletonStyle::kCmuMotionBuilder, SkeletonStyle::kCmu3dsMax, SkeletonStyle::kLafanMixamo,
                     SkeletonStyle::kBandaiNamco, SkeletonStyle::k100Style}) {
    const auto& names = joint_name_map(style);
    for (int k : {0, 1, 2, 4, 5, 7, 8, 15, 16, 17, 18, 19, 20, 21})
      EXPECT_FALSE(names[k].empty()) << style_name(style) << " joint " << k;
  }
}

}  // namespace

namespace {

using namespace bml::bodies;

// A BVH of SMPL's own tree in the T-pose with one style's joint names, written in
// the given units and axes (file = axes * body), with two frames of motion.
std::string synthetic_bvh(SkeletonStyle style, double unit_m, const Eigen::Matrix3d& axes,
                          const std::string& prefix) {
  const Joints rest = reference_rest_joints();
  const auto& names = joint_name_map(style);
  // Mapped joints only; an unmapped one hands its children to its parent.
  std::array<int, kNumJoints> parent{};
  for (int k = 0; k < kNumJoints; ++k) {
    int p = kParents[k];
    while (p > 0 && names[p].empty()) p = kParents[p];
    parent[k] = p;
  }
  auto name = [&](int k) {
    std::string n(names[k]);
    return prefix + n.substr(0, n.find('|'));
  };
  std::string out = "HIERARCHY\n";
  int channels = 0;
  // Depth-first writer.
  std::function<void(int, int)> write = [&](int k, int depth) {
    const std::string pad(static_cast<size_t>(depth), ' ');
    out += pad + (k == 0 ? "ROOT " : "JOINT ") + name(k) + "\n" + pad + "{\n";
    const Eigen::Vector3d off =
        k == 0 ? Eigen::Vector3d::Zero()
               : Eigen::Vector3d(axes * (rest.row(k) - rest.row(parent[k])).transpose() / unit_m);
    out += pad + " OFFSET " + std::to_string(off.x()) + " " + std::to_string(off.y()) + " " +
           std::to_string(off.z()) + "\n";
    out += pad + (k == 0 ? " CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                         : " CHANNELS 3 Zrotation Xrotation Yrotation\n");
    channels += k == 0 ? 6 : 3;
    bool child = false;
    for (int c = 1; c < kNumJoints; ++c)
      if (!names[c].empty() && parent[c] == k) {
        write(c, depth + 1);
        child = true;
      }
    if (!child) out += pad + " End Site\n" + pad + " {\n" + pad + "  OFFSET 0 0 1\n" + pad + " }\n";
    out += pad + "}\n";
  };
  write(0, 0);
  out += "MOTION\nFrames: 3\nFrame Time: 0.0333333\n";
  for (int f = 0; f < 3; ++f) {
    for (int c = 0; c < channels; ++c) {
      // Root position (metres 0.9 up in body terms), then rotations that vary per channel.
      double v = 0.0;
      if (c < 3)
        v = (axes * Eigen::Vector3d(0.1 * f, 0.9, 0.2 * f))[c] / unit_m;
      else
        v = f == 0 ? 0.0 : 25.0 * std::sin(1.3 * c + f);
      out += std::to_string(v) + (c + 1 < channels ? " " : "\n");
    }
  }
  return out;
}

TEST(Retarget, OwnSkeletonInOtherStylesUnitsAndAxesIsReproduced) {
  Eigen::Matrix3d z_up;  // file x = body x, file y = -body z, file z = body y
  z_up << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  Eigen::Matrix3d x_fwd;  // file x = body z, file y = body y, file z = -body x
  x_fwd << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  struct Variant {
    SkeletonStyle style;
    double unit_m;
    const char* unit;
    Eigen::Matrix3d axes;
    const char* prefix;
  };
  const Variant variants[] = {{SkeletonStyle::kLafanMixamo, 0.01, "cm", z_up, "mixamorig:"},
                              {SkeletonStyle::kBandaiNamco, 0.01, "cm", Eigen::Matrix3d::Identity(), ""},
                              {SkeletonStyle::k100Style, 0.0254, "inch", x_fwd, ""},
                              {SkeletonStyle::kCmuMotionBuilder, 1.0, "m", z_up, ""},
                              {SkeletonStyle::kCmu3dsMax, 0.001, "mm", Eigen::Matrix3d::Identity(), ""}};
  const Joints rest = reference_rest_joints();
  for (const Variant& v : variants) {
    SCOPED_TRACE(std::string(style_name(v.style)));
    const BvhMotion bvh = parse_bvh(synthetic_bvh(v.style, v.unit_m, v.axes, v.prefix), "synthetic.bvh");
    RetargetOptions o;
    o.keep_tpose_frame = true;
    const RetargetResult r = retarget(bvh, o);
    EXPECT_EQ(r.report.style, v.style);
    EXPECT_EQ(r.report.unit_name, v.unit);
    EXPECT_TRUE(r.report.axes.isApprox(v.axes.transpose())) << r.report.axes;
    EXPECT_NEAR(r.report.trajectory_scale, 1.0, 1e-4);
    ASSERT_EQ(r.clip.frames(), 3);
    // Same skeleton: root-relative joints equal the file's, turned into the body frame.
    const auto joints = clip_joints(r.clip, rest);
    for (int t = 0; t < 3; ++t) {
      const BvhPose p = bvh.pose(t);
      const Eigen::Vector3d root = p.position[0];
      for (int k = 0; k < kNumJoints; ++k) {
        const int j = bvh.find(v.prefix + std::string(joint_name_map(v.style)[k])
                                              .substr(0, std::string(joint_name_map(v.style)[k]).find('|')));
        if (joint_name_map(v.style)[k].empty()) continue;
        ASSERT_GE(j, 0);
        const Eigen::Vector3d src = v.unit_m * (v.axes.transpose() * (p.position[j] - root));
        const Eigen::Vector3d dst = (joints[t].row(k) - joints[t].row(0)).transpose();
        EXPECT_LT((src - dst).norm(), 2e-4) << "frame " << t << " joint " << k;
      }
    }
  }
}

}  // namespace
