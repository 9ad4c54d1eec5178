// The official-SMPL path, tested on a small file of SMPL's .npz layout that
// the test writes itself (SMPL itself cannot ship).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "bml/bodies/body_model.hpp"
#include "bml/core/error.hpp"
#include "bml/core/npy.hpp"
#include "bml/core/rng.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace bml::bodies {
namespace {

constexpr int kPerJoint = 8;
constexpr int kV = kNumJoints * kPerJoint;
constexpr int kB = 10;

// A tiny SMPL-like model: a small cube of vertices around each joint of a
// stick skeleton, weighted to its joint and parent, with random blend shapes.
struct TinySmpl {
  std::vector<double> v_template, shapedirs, posedirs, regressor, weights;
  std::vector<int64_t> kintree;
  std::vector<uint32_t> faces;

  TinySmpl() {
    Stream s(5, 0, "tiny-smpl");
    Eigen::Matrix<double, kNumJoints, 3> j;
    j.row(0).setZero();
    for (int k = 1; k < kNumJoints; ++k)
      j.row(k) = j.row(kParents[size_t(k)]) +
                 Eigen::RowVector3d(s.normal(0, 0.1), s.normal(0, 0.1) + 0.05, s.normal(0, 0.05));
    v_template.resize(kV * 3);
    weights.assign(kV * kNumJoints, 0.0);
    regressor.assign(kNumJoints * kV, 0.0);
    for (int k = 0; k < kNumJoints; ++k)
      for (int c = 0; c < kPerJoint; ++c) {
        const int v = k * kPerJoint + c;
        const Eigen::Vector3d corner(c & 1 ? 0.02 : -0.02, c & 2 ? 0.02 : -0.02, c & 4 ? 0.02 : -0.02);
        for (int d = 0; d < 3; ++d) v_template[size_t(3 * v + d)] = j(k, d) + corner[d];
        const int p = kParents[size_t(k)];
        weights[size_t(v * kNumJoints + k)] = p < 0 ? 1.0 : 0.7;
        if (p >= 0) weights[size_t(v * kNumJoints + p)] = 0.3;
        regressor[size_t(k * kV + v)] = 1.0 / kPerJoint;
        if (c < 6) {
          const int base = k * kPerJoint;
          faces.insert(faces.end(), {uint32_t(base), uint32_t(base + 1 + c % 6), uint32_t(base + 7)});
        }
      }
    shapedirs.resize(kV * 3 * kB);
    for (auto& x : shapedirs) x = s.normal(0, 0.01);
    posedirs.resize(size_t(kV) * 3 * kNumPoseFeatures);
    for (auto& x : posedirs) x = s.normal(0, 0.005);
    kintree.resize(2 * kNumJoints);
    for (int k = 0; k < kNumJoints; ++k) {
      kintree[size_t(k)] = k == 0 ? int64_t(4294967295) : kParents[size_t(k)];
      kintree[size_t(kNumJoints + k)] = k;
    }
  }

  npy::Archive archive() const {
    npy::Archive a;
    a["v_template"] = npy::Array::from_double({kV, 3}, v_template);
    a["shapedirs"] = npy::Array::from_double({kV, 3, kB}, shapedirs);
    a["posedirs"] = npy::Array::from_double({kV, 3, size_t(kNumPoseFeatures)}, posedirs);
    a["J_regressor"] = npy::Array::from_double({kNumJoints, kV}, regressor);
    a["weights"] = npy::Array::from_double({kV, kNumJoints}, weights);
    a["kintree_table"] = npy::Array::from_int64({2, kNumJoints}, kintree);
    a["f"] = npy::Array::from_uint32({faces.size() / 3, 3}, faces);
    return a;
  }
};

// SMPL's forward pass written out plainly, independent of the library's LBS.
Eigen::MatrixXd smpl_forward(const TinySmpl& m, const Eigen::VectorXd& beta, const Pose& pose,
                             const Eigen::Vector3d& trans) {
  Eigen::MatrixXd v(kV, 3);
  for (int i = 0; i < kV; ++i)
    for (int d = 0; d < 3; ++d) {
      double x = m.v_template[size_t(3 * i + d)];
      for (int b = 0; b < kB; ++b) x += m.shapedirs[size_t((3 * i + d) * kB + b)] * beta[b];
      v(i, d) = x;
    }
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(kNumJoints, 3);
  for (int k = 0; k < kNumJoints; ++k)
    for (int i = 0; i < kV; ++i) j.row(k) += m.regressor[size_t(k * kV + i)] * v.row(i);
  std::vector<Eigen::Matrix3d> r(kNumJoints);
  for (int k = 0; k < kNumJoints; ++k) {
    const Eigen::Vector3d aa = pose.segment<3>(3 * k);
    r[size_t(k)] = aa.norm() > 0 ? Eigen::AngleAxisd(aa.norm(), aa.normalized()).toRotationMatrix()
                                 : Eigen::Matrix3d::Identity();
  }
  Eigen::VectorXd feat(kNumPoseFeatures);
  for (int k = 1; k < kNumJoints; ++k) {
    const Eigen::Matrix3d d = r[size_t(k)] - Eigen::Matrix3d::Identity();
    for (int a = 0; a < 9; ++a) feat[9 * (k - 1) + a] = d(a / 3, a % 3);
  }
  for (int i = 0; i < kV; ++i)
    for (int d = 0; d < 3; ++d)
      for (int p = 0; p < kNumPoseFeatures; ++p)
        v(i, d) += m.posedirs[size_t((3 * i + d) * kNumPoseFeatures + p)] * feat[p];
  std::vector<Eigen::Matrix4d> g(kNumJoints);
  for (int k = 0; k < kNumJoints; ++k) {
    Eigen::Matrix4d local = Eigen::Matrix4d::Identity();
    local.topLeftCorner<3, 3>() = r[size_t(k)];
    const int p = kParents[size_t(k)];
    local.topRightCorner<3, 1>() =
        (p < 0 ? Eigen::RowVector3d(j.row(k)) : Eigen::RowVector3d(j.row(k) - j.row(p))).transpose();
    g[size_t(k)] = p < 0 ? local : g[size_t(p)] * local;
  }
  Eigen::MatrixXd out(kV, 3);
  for (int i = 0; i < kV; ++i) {
    Eigen::Matrix4d t = Eigen::Matrix4d::Zero();
    for (int k = 0; k < kNumJoints; ++k) {
      Eigen::Matrix4d a = g[size_t(k)];
      a.topRightCorner<3, 1>() -= g[size_t(k)].topLeftCorner<3, 3>() * j.row(k).transpose();
      t += m.weights[size_t(i * kNumJoints + k)] * a;
    }
    out.row(i) = (t * v.row(i).transpose().homogeneous()).head<3>().transpose() + trans.transpose();
  }
  return out;
}

TEST(SmplNpzBody, PosesExactlyLikeSmplIncludingPoseBlendShapes) {
  const TinySmpl tiny;
  const auto path = test::scratch_dir() / "tiny_smpl.npz";
  npy::save_npz(path, tiny.archive());
  const auto body = load_smpl_npz(path);
  EXPECT_EQ(body->num_vertices(), kV);
  EXPECT_EQ(body->num_betas(), kB);
  EXPECT_EQ(body->num_faces(), int(tiny.faces.size() / 3));

  Stream s(2, 0, "pose");
  Eigen::VectorXd beta(kB);
  for (int b = 0; b < kB; ++b) beta[b] = s.normal();
  Pose pose;
  for (int i = 0; i < pose.size(); ++i) pose[i] = s.normal(0, 0.4);
  const Eigen::Vector3d trans(0.3, -0.1, 2.0);
  const PosedBody posed = body->pose(beta, pose, trans);
  const Eigen::MatrixXd expected = smpl_forward(tiny, beta, pose, trans);
  EXPECT_LT((Eigen::MatrixXd(posed.vertices) - expected).cwiseAbs().maxCoeff(), 1e-12);

  // The pose blend shapes matter: without them the answer differs.
  TinySmpl flat = tiny;
  std::fill(flat.posedirs.begin(), flat.posedirs.end(), 0.0);
  EXPECT_GT((expected - smpl_forward(flat, beta, pose, trans)).cwiseAbs().maxCoeff(), 1e-3);
  // Parts are the joint with the largest weight.
  EXPECT_EQ(body->parts()[size_t(5 * kPerJoint)], 5);
}

// Writes the tiny model with one array changed and expects a one-line error naming it.
void expect_refused(const std::function<void(npy::Archive&)>& spoil, const std::string& needle) {
  npy::Archive a = TinySmpl().archive();
  spoil(a);
  const auto path = test::scratch_dir() / "spoilt_smpl.npz";
  npy::save_npz(path, a);
  try {
    load_smpl_npz(path);
    FAIL() << "accepted a model with " << needle;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("spoilt_smpl.npz"), std::string::npos) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(SmplNpzBody, RefusesBrokenModels) {
  expect_refused([](npy::Archive& a) { a.erase("posedirs"); }, "posedirs");
  expect_refused(
      [](npy::Archive& a) {
        std::vector<int64_t> k(48, 0);
        a["kintree_table"] = npy::Array::from_int64({2, 24}, k);
      },
      "kintree_table");
  expect_refused(
      [](npy::Archive& a) {
        std::vector<double> w(kV * 3, 0.0);
        w[4] = std::numeric_limits<double>::quiet_NaN();
        a["v_template"] = npy::Array::from_double({kV, 3}, w);
      },
      "v_template");
  expect_refused(
      [](npy::Archive& a) {
        a["weights"] = npy::Array::from_double({kV, kNumJoints}, std::vector<double>(kV * kNumJoints, 0.5));
      },
      "weights");
  expect_refused(
      [](npy::Archive& a) {
        a["shapedirs"] = npy::Array::from_double({kV, 2, 3}, std::vector<double>(kV * 6));
      },
      "shapedirs");
  expect_refused(
      [](npy::Archive& a) {
        a["f"] = npy::Array::from_uint32({1, 3}, {0, 1, uint32_t(kV)});
      },
      "f");
}

}  // namespace
}  // namespace bml::bodies
