#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "bml/bodies/amass.hpp"
#include "bml/core/error.hpp"
#include "bml/core/npy.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace {

using namespace bml::bodies;
using bml::npy::Array;

// An AMASS-like SMPL-H archive (Z-up) with T frames of smooth motion.
bml::npy::Archive amass_archive(size_t frames, size_t width = 156) {
  std::vector<double> poses(frames * width), trans(frames * 3);
  for (size_t t = 0; t < frames; ++t) {
    for (size_t c = 0; c < width; ++c) poses[t * width + c] = 0.3 * std::sin(0.05 * t + 0.7 * c);
    trans[t * 3 + 0] = 0.01 * t;
    trans[t * 3 + 1] = -0.02 * t;
    trans[t * 3 + 2] = 0.95;
  }
  bml::npy::Archive a;
  a["poses"] = Array::from_double({frames, width}, poses);
  a["trans"] = Array::from_double({frames, 3}, trans);
  a["betas"] = Array::from_double({16}, std::vector<double>(16, 0.1));
  a["mocap_framerate"] = Array::from_double({}, {120.0});
  a["dmpls"] = Array::from_double({frames, 8}, std::vector<double>(frames * 8, 0.0));
  // gender as numpy writes it: '<U4'.
  Array g;
  g.dtype = "<U4";
  for (char c : std::string("male")) g.bytes.insert(g.bytes.end(), {uint8_t(c), 0, 0, 0});
  a["gender"] = g;
  return a;
}

std::string input_error(const std::filesystem::path& p) {
  try {
    load_amass(p);
  } catch (const bml::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(AmassReader, TurnsZUpIntoTheBodyFrame) {
  const auto dir = bml::test::scratch_dir();
  const auto archive = amass_archive(50);
  bml::npy::save_npz(dir / "walk_poses.npz", archive);
  const MotionClip clip = load_amass(dir / "walk_poses.npz");
  EXPECT_EQ(clip.frames(), 50);
  EXPECT_EQ(clip.fps, 120.0);
  EXPECT_EQ(clip.betas.size(), 16);
  EXPECT_EQ(clip.name, "walk_poses");
  // Hand joints of SMPL (22, 23) are not in SMPL-H's body block.
  EXPECT_EQ(clip.poses.rightCols(6).cwiseAbs().maxCoeff(), 0.0);

  // Joints of the loaded clip are the Z-up joints turned by x' = x, y' = z, z' = -y.
  AmassOptions raw;
  raw.z_up = false;
  const MotionClip zup = load_amass(dir / "walk_poses.npz", raw);
  const Joints rest = reference_rest_joints();
  const auto a = clip_joints(clip, rest);
  const auto b = clip_joints(zup, rest);
  for (int t = 0; t < clip.frames(); t += 7)
    for (int k = 0; k < kNumJoints; ++k) {
      const Eigen::Vector3d z = b[t].row(k).transpose();
      EXPECT_LT((a[t].row(k).transpose() - Eigen::Vector3d(z.x(), z.z(), -z.y())).norm(), 1e-9);
    }
}

TEST(AmassReader, RoundTripsThroughSmplNpz) {
  const auto dir = bml::test::scratch_dir();
  bml::npy::save_npz(dir / "in.npz", amass_archive(30, 72));
  const MotionClip clip = load_amass(dir / "in.npz");
  save_smpl_npz(dir / "out.npz", clip, reference_rest_joints());
  const auto out = bml::npy::load_npz(dir / "out.npz");
  out.at("poses").require_shape({30, 72});
  out.at("joints").require_shape({30, 24, 3});
  out.at("betas").require_shape({16});
  EXPECT_EQ(out.at("fps").as_double()[0], 120.0);
  AmassOptions y_up;
  y_up.z_up = false;
  const MotionClip back = load_amass(dir / "out.npz", y_up);
  EXPECT_LT((back.poses - clip.poses).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((back.trans - clip.trans).cwiseAbs().maxCoeff(), 1e-12);
  const auto j = clip_joints(clip, reference_rest_joints());
  EXPECT_NEAR(out.at("joints").as_double()[3 * 24 * 5 + 3 * 7 + 1], j[5](7, 1), 1e-12);
}

TEST(AmassReader, RefusesBrokenArchives) {
  const auto dir = bml::test::scratch_dir();
  auto write = [&](const char* name, bml::npy::Archive a) {
    bml::npy::save_npz(dir / name, a);
    return dir / name;
  };
  auto a = amass_archive(10);
  a.erase("trans");
  EXPECT_EQ(input_error(write("notrans.npz", a)), (dir / "notrans.npz").string() + ": missing array 'trans'");
  EXPECT_NE(input_error(write("width.npz", amass_archive(10, 70))).find("poses.npy: poses has 70 columns"),
            std::string::npos);
  a = amass_archive(10);
  a["trans"] = Array::from_double({9, 3}, std::vector<double>(27, 0.0));
  EXPECT_NE(input_error(write("rows.npz", a)).find("trans.npy: shape (9, 3) where (10, 3) is expected"),
            std::string::npos);
  a = amass_archive(10);
  a["mocap_framerate"] = Array::from_double({}, {1e6});
  EXPECT_NE(input_error(write("fps.npz", a)).find("absurd frame rate"), std::string::npos);
  a = amass_archive(10);
  std::vector<double> p(10 * 156, 0.0);
  p[500] = std::nan("");
  a["poses"] = Array::from_double({10, 156}, p);
  EXPECT_NE(input_error(write("nan.npz", a)).find("poses.npy: non-finite value at element 500"),
            std::string::npos);
  // A truncated archive.
  const auto good = write("good.npz", amass_archive(200));
  std::ifstream in(good, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(dir / "cut.npz", std::ios::binary).write(bytes.data(), 5000);
  EXPECT_NE(input_error(dir / "cut.npz").find("cut.npz: not a readable .npz"), std::string::npos);
}

}  // namespace
