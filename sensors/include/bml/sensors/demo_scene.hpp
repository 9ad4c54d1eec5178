#pragma once
// A procedural test scene for inspection and benchmarks: ground, walls, box occluders and a
// human-sized figure (~10k triangles) that can walk and swing its limbs.
#include <bml/sensors/ray_caster.hpp>
#include <bml/sensors/sweep.hpp>
#include <bml/sensors/triangle_mesh.hpp>
#include <vector>

namespace bml::sensors {

// Axis-aligned box centred at `centre` with half sizes `half`.
TriangleMesh make_box(const Eigen::Vector3f& centre, const Eigen::Vector3f& half);
// UV sphere-like ellipsoid with `rings` x `segments` quads.
TriangleMesh make_ellipsoid(const Eigen::Vector3f& centre, const Eigen::Vector3f& radii, int rings,
                            int segments);

// A figure of ellipsoids (torso, head, arms, legs) whose limbs swing with phase;
// vertex_part gives the part of every vertex.
struct DemoFigure {
  struct Part {
    Eigen::Vector3f centre, radii;
  };
  TriangleMesh rest;
  // The ellipsoids in the rest pose (for primitive-based comparisons).
  std::vector<Part> parts;
  std::vector<int16_t> vertex_part;
  Eigen::Vector3f position = Eigen::Vector3f(5.0f, 0.0f, 0.0f);
  // Writes the deformed vertices at walking phase (rad) and position into `out`.
  void pose(float phase, const Eigen::Vector3f& at, std::vector<float>& out) const;
  // A box holding the figure at `at` in every phase (each part swept around its pivot).
  Eigen::AlignedBox3d bounds(const Eigen::Vector3f& at) const;
};
DemoFigure make_demo_figure(int triangles_target = 10000);

struct DemoScene {
  GeometryId ground = kNoGeometry;
  GeometryId figure = kNoGeometry;
  std::vector<GeometryId> occluders;
  DemoFigure body;
  // Boxes as (centre, half size), also used to build MuJoCo comparisons.
  std::vector<std::pair<Eigen::Vector3f, Eigen::Vector3f>> boxes;
};
// Adds the scene to `caster` (ground, 4 walls + `occluders` boxes, one deforming figure).
DemoScene build_demo_scene(RayCaster& caster, int occluders = 24);

// The figure walking along +Y at `speed` m/s from its start position, swinging its limbs at
// 6 rad/s. With `cull`, a slice that cannot reach the figure disables it instead of posing it.
WorldAtTime walking_figure(DemoScene& scene, double speed_m_s = 1.5, bool cull = true);

}  // namespace bml::sensors
