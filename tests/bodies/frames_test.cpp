#include "bml/bodies/frames.hpp"

#include <gtest/gtest.h>

namespace bml::bodies {
namespace {

TEST(Frames, BodyUpIsWorldUp) {
  EXPECT_TRUE(body_to_world(Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitZ()));
}

TEST(Frames, SubjectFacesWorldXWithLeftTowardsY) {
  EXPECT_TRUE(body_to_world(Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(body_to_world(Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));
}

TEST(Frames, IsAProperRotationAndInvertible) {
  const Eigen::Matrix3d r = body_to_world_rotation();
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  EXPECT_TRUE((r * r.transpose()).isIdentity(1e-12));
  const Eigen::Vector3d p(0.3, -1.2, 0.7);
  EXPECT_TRUE(world_to_body(body_to_world(p)).isApprox(p));
  EXPECT_TRUE((world_to_body() * (body_to_world() * p)).isApprox(p));
}

}  // namespace
}  // namespace bml::bodies
