#include "bml/bodies/shape_space.hpp"

#include <gtest/gtest.h>

#include "bml/bodies/body_model.hpp"

namespace bml::bodies {
namespace {

Eigen::VectorXd unit(int i, double t = 1.0) {
  Eigen::VectorXd b = Eigen::VectorXd::Zero(kNumBetas);
  b[i] = t;
  return b;
}

double dist(const Joints& j, const char* a, const char* b) {
  return (j.row(joint_index(a)) - j.row(joint_index(b))).norm();
}

// Extent along `axis` of the vertices of the given parts.
double extent(const BodyModel& body, const Vertices& v, std::initializer_list<int> parts, int axis) {
  double lo = 1e9, hi = -1e9;
  for (int i = 0; i < body.num_vertices(); ++i)
    for (int p : parts)
      if (body.parts()[size_t(i)] == p) {
        lo = std::min(lo, v(i, axis));
        hi = std::max(hi, v(i, axis));
      }
  return hi - lo;
}

TEST(ShapeSpace, EveryCoefficientIsDocumented) {
  for (const auto& c : kShapeCoefficients) {
    EXPECT_FALSE(c.name.empty());
    EXPECT_FALSE(c.meaning.empty());
  }
}

TEST(ShapeSpace, SamplerIsAPureFunctionOfItsStream) {
  Stream a(42, 3, "beta"), b(42, 3, "beta"), c(43, 3, "beta");
  const Eigen::VectorXd x = sample_beta(a), y = sample_beta(b), z = sample_beta(c);
  EXPECT_EQ(x, y);
  EXPECT_NE(x, z);
}

TEST(ShapeSpace, SampledAdultsArePlausible) {
  const auto body = open_body();
  double lo = 9, hi = 0, mean = 0;
  const int n = 300;
  for (int i = 0; i < n; ++i) {
    Stream s(1, uint64_t(i), "beta");
    const double h = stature(body->rest_vertices(sample_beta(s)));
    lo = std::min(lo, h);
    hi = std::max(hi, h);
    mean += h / n;
  }
  EXPECT_GT(lo, 1.47);
  EXPECT_LT(hi, 1.97);
  EXPECT_LT(lo, 1.60);
  EXPECT_GT(hi, 1.80);
  EXPECT_NEAR(mean, kMeanStature, 0.03);
}

TEST(ShapeSpace, CoefficientsDoWhatTheirDocumentationSays) {
  const auto body = open_body();
  const BodyModel& b = *body;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(kNumBetas);
  const Vertices v0 = b.rest_vertices(zero);
  const Joints j0 = b.rest_joints(zero);
  const auto v = [&](int i) { return b.rest_vertices(unit(i)); };
  const auto j = [&](int i) { return b.rest_joints(unit(i)); };

  EXPECT_NEAR(stature(v(0)) - stature(v0), 0.09, 0.012);
  EXPECT_GT(extent(b, v(1), {3}, 0), 1.06 * extent(b, v0, {3}, 0));
  EXPECT_NEAR(dist(j(2), "left_shoulder", "right_shoulder") - dist(j0, "left_shoulder", "right_shoulder"),
              0.05, 0.01);
  EXPECT_NEAR(dist(j(3), "left_hip", "right_hip") - dist(j0, "left_hip", "right_hip"), 0.02, 0.004);
  EXPECT_NEAR(stature(v(4)), stature(v0), 0.015);
  EXPECT_NEAR(dist(j(4), "left_hip", "left_ankle") / dist(j0, "left_hip", "left_ankle"), 1.05, 0.01);
  EXPECT_NEAR(dist(j(5), "left_shoulder", "left_wrist") / dist(j0, "left_shoulder", "left_wrist"), 1.06,
              0.01);
  EXPECT_NEAR(extent(b, v(6), {15}, 1) / extent(b, v0, {15}, 1), 1.06, 0.015);
  EXPECT_GT(extent(b, v(7), {9}, 2), 1.06 * extent(b, v0, {9}, 2));
  EXPECT_GT(extent(b, v(8), {3}, 2), 1.07 * extent(b, v0, {3}, 2));
  EXPECT_GT(extent(b, v(9), {4}, 0), 1.05 * extent(b, v0, {4}, 0));
  EXPECT_GT(dist(j(10), "neck", "head"), 1.08 * dist(j0, "neck", "head"));
  EXPECT_NEAR(extent(b, v(11), {7, 10}, 2) / extent(b, v0, {7, 10}, 2), 1.07, 0.015);
}

TEST(ShapeSpace, BlendShapesAreLinear) {
  const auto body = open_body();
  const Vertices v0 = body->rest_vertices(Eigen::VectorXd::Zero(kNumBetas));
  Stream s(9, 0, "beta");
  const Eigen::VectorXd beta = sample_beta(s);
  const Vertices sum = body->rest_vertices(beta) - v0;
  const Vertices twice = body->rest_vertices(2 * beta) - v0;
  EXPECT_LT((twice - 2 * sum).cwiseAbs().maxCoeff(), 1e-12);
}

}  // namespace
}  // namespace bml::bodies
