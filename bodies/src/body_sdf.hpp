#pragma once
// The open body's sculpture: an average adult in SMPL's T-pose (Y up, facing
// +Z, pelvis joint at the origin, soles at y = -0.95, crown at y = 0.75) as a
// smooth union of signed-distance primitives, each owned by one body part:
// a torso swept from superellipse cross-sections, tapered capsules for the
// limbs and neck, ellipsoids for muscles, buttocks, head, nose, chin and ears,
// rounded boxes for the mitt hands and shoe-like feet.
#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "bml/bodies/skinning.hpp"

namespace bml::bodies::detail {

class BodySdf {
 public:
  // The designed average adult.
  BodySdf();

  // Signed distance (approximate, negative inside) to the whole body.
  double distance(const Eigen::Vector3d& p) const;
  // Per part, the distance to that part's own primitives (+inf for none).
  std::array<double, kNumJoints> part_distances(const Eigen::Vector3d& p) const;
  // The designed joint positions (what the regressor reproduces at beta = 0).
  const Joints& joints() const { return joints_; }
  // A box holding the whole body with a margin.
  Eigen::AlignedBox3d bounds() const;

  enum class Kind { kRoundCone, kEllipsoid, kRoundBox, kTorso };
  struct Primitive {
    Kind kind;
    int part;
    double blend;           // smooth-union radius with what came before
    Eigen::Vector3d a;      // cone start / centre
    Eigen::Vector3d b;      // cone end / radii / half extents
    double r1 = 0, r2 = 0;  // cone radii / box rounding
  };

 private:
  double primitive_distance(const Primitive& q, const Eigen::Vector3d& p) const;
  double torso_distance(const Eigen::Vector3d& p) const;

  Joints joints_;
  std::vector<Primitive> primitives_;
  // Torso cross-sections: y, half width, half depth, centre z.
  std::vector<std::array<double, 4>> sections_;
};

}  // namespace bml::bodies::detail
