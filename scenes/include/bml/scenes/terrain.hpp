#pragma once
// The ground of one sequence, z = height(x, y) in the world frame. A plane is z = 0. A slope
// or a heightfield is sampled on a square grid of half-width extent_m around the origin; the
// two triangles of each grid cell are exactly the surface the rays hit (mesh()) and the heights
// MuJoCo's height field collides with. Beyond the grid the ground continues as the slope's plane.
// sample() is a pure function of (spec, seed, sequence index).
#include <Eigen/Geometry>
#include <bml/bodies/motion_clip.hpp>
#include <bml/scenes/scene_spec.hpp>
#include <bml/sensors/triangle_mesh.hpp>
#include <cstdint>
#include <vector>

namespace bml::scenes {

class Terrain {
 public:
  Terrain() = default;  // the plane z = 0
  static Terrain sample(const GroundSpec& spec, uint64_t seed, uint64_t sequence);

  bool flat() const { return heights_.empty(); }
  // The height of the triangulated surface at (x, y).
  double height(double x, double y) const;
  // The lowest ground under a rectangle of half extents `half` turned by `yaw` about `centre`
  // (its corners, edge midpoints and centre): where a box's base goes so that no side floats.
  double floor_under(const Eigen::Vector2d& centre, const Eigen::Vector2d& half, double yaw) const;
  // The surface for the ray caster: the grid and the slope's plane around it, out to 250 m.
  sensors::TriangleMesh mesh() const;

  // The grid: samples() x samples() heights, row r at y = -extent + r * cell, column c at
  // x = -extent + c * cell, stored row by row.
  int samples() const { return n_ + 1; }
  double extent() const { return extent_; }
  double cell() const { return cell_; }
  const std::vector<float>& heights() const { return heights_; }

 private:
  double plane(double x, double y) const { return gx_ * x + gy_ * y; }
  double gx_ = 0, gy_ = 0;  // the slope's gradient
  double extent_ = 0, cell_ = 0;
  int n_ = 0;  // cells per side
  std::vector<float> heights_;
};

// Half-width of the ground patch the ray caster sees.
inline constexpr double kGroundHalfWidth = 250.0;

// The clip with the ground height under its root added to the translation, so that a motion made
// for flat ground (soles at y = 0) walks on the terrain: world_from_body places the clip.
bodies::MotionClip on_terrain(const bodies::MotionClip& clip, const Terrain& terrain,
                              const Eigen::Isometry3d& world_from_body);

}  // namespace bml::scenes
