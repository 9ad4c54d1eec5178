#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <string>

#include "bml/bodies/bvh.hpp"
#include "bml/core/error.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace {

using bml::bodies::parse_bvh;

// A root with a position and rotation, one child joint, two frames.
std::string two_joint_bvh(const std::string& motion) {
  return "HIERARCHY\n"
         "ROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation "
         "Yrotation Xrotation\n"
         "  JOINT Knee\n  {\n    OFFSET 0 -10 0\n    CHANNELS 3 Zrotation Yrotation Xrotation\n"
         "    End Site\n    {\n      OFFSET 0 -5 0\n    }\n  }\n}\n" +
         motion;
}

std::string input_error(const std::string& text) {
  try {
    parse_bvh(text, "t.bvh");
  } catch (const bml::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(BvhReader, ParsesHierarchyAndComputesKinematics) {
  const auto m = parse_bvh(two_joint_bvh("MOTION\nFrames: 2\nFrame Time: 0.0083333\n"
                                         "1 2 3 0 0 0 0 0 0\n"
                                         "0 0 0 90 0 0 0 0 -90\n"),
                           "t.bvh");
  ASSERT_EQ(m.joints.size(), 2u);
  EXPECT_EQ(m.num_channels(), 9);
  EXPECT_EQ(m.num_frames(), 2);
  EXPECT_EQ(m.joints[1].parent, 0);
  EXPECT_EQ(m.joints[1].first_channel, 6);
  EXPECT_TRUE(m.joints[1].has_end_site);
  EXPECT_NEAR(m.frame_time, 0.0083333, 1e-12);

  const auto p0 = m.pose(0);
  EXPECT_TRUE(p0.position[1].isApprox(Eigen::Vector3d(1, -8, 3)));
  // Root turned 90 deg about Z: the knee offset (0, -10, 0) points along +X.
  const auto p1 = m.pose(1);
  EXPECT_NEAR((p1.position[1] - Eigen::Vector3d(10, 0, 0)).norm(), 0.0, 1e-9);
  // The knee's -90 deg about X, composed after the root's Z turn.
  const Eigen::Matrix3d expect = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                 Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_TRUE(p1.rotation[1].isApprox(expect, 1e-9));
}

TEST(BvhReader, RefusesBrokenFiles) {
  const std::string head = "MOTION\nFrames: 2\nFrame Time: 0.01\n";
  EXPECT_EQ(input_error(two_joint_bvh(head + "0 0 0 0 0 0 0 0 0\n")),
            "t.bvh:20:1: truncated motion: 2 frames declared, 1 found");
  EXPECT_EQ(input_error(two_joint_bvh(head + "0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0\n")),
            "t.bvh:20:16: frame 1 has 8 values, expected 9");
  EXPECT_EQ(input_error(two_joint_bvh(head + "0 0 0 0 nan 0 0 0 0\n0 0 0 0 0 0 0 0 0\n")),
            "t.bvh:19:9: non-finite a channel value 'nan'");
  EXPECT_NE(input_error(two_joint_bvh(head + "0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 0 0\n"))
                .find("has more than 9 values"),
            std::string::npos);
  EXPECT_NE(input_error(two_joint_bvh("MOTION\nFrames: 1\nFrame Time: 0\n0 0 0 0 0 0 0 0 0\n"))
                .find("t.bvh:18:13: absurd frame time 0"),
            std::string::npos);
  EXPECT_NE(input_error(two_joint_bvh("MOTION\nFrames: 1\nFrame Time: 5\n0 0 0 0 0 0 0 0 0\n"))
                .find("absurd frame time"),
            std::string::npos);
  EXPECT_NE(input_error(two_joint_bvh("MOTION\nFrames: -3\n")).find("frame count must be"),
            std::string::npos);
  EXPECT_NE(input_error("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xrotation Wrotation")
                .find("t.bvh:5:24: unknown channel 'Wrotation'"),
            std::string::npos);
  EXPECT_NE(input_error("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 zero\n")
                .find("t.bvh:4:14: expected a number for OFFSET"),
            std::string::npos);
  EXPECT_NE(input_error("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 1 Xrotation\n"
                        "  JOINT Hips\n  {")
                .find("duplicate joint name 'Hips'"),
            std::string::npos);
  EXPECT_NE(input_error("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 1 Xrotation\n")
                .find("unexpected end of file"),
            std::string::npos);
  EXPECT_NE(input_error("").find("t.bvh:1:1: unexpected end of file, expected HIERARCHY"), std::string::npos);
}

TEST(BvhReader, ReadsRealCmuFiles) {
  BML_REQUIRE_SHARED(dir, "mocap/cmu");
  const auto m = bml::bodies::load_bvh(dir / "131_01.bvh");
  EXPECT_EQ(m.num_frames(), 994);
  EXPECT_NEAR(1.0 / m.frame_time, 120.0, 0.01);
  EXPECT_GE(m.find("LeftHip"), 0);
  EXPECT_GE(m.find("lhand"), 0);
  const auto mb = bml::bodies::load_bvh(dir / "16_27.bvh");
  EXPECT_EQ(mb.num_frames(), 244);
  EXPECT_GE(mb.find("LeftUpLeg"), 0);
  // Every joint's channel block lies inside the frame.
  for (const auto& j : mb.joints)
    EXPECT_LE(j.first_channel + static_cast<int>(j.channels.size()), mb.num_channels());
}

}  // namespace
