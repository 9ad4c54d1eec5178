#pragma once
// Triangle meshes of the scene's primitives, for the ray caster.
#include <Eigen/Core>
#include <bml/scenes/layout.hpp>
#include <bml/sensors/triangle_mesh.hpp>

namespace bml::scenes {

// An axis-aligned box with its base centre at the origin (outward-facing triangles).
sensors::TriangleMesh box_mesh(const Eigen::Vector3d& size);
// A square ground patch of half-width `half_m` at z = 0, split into cells.
sensors::TriangleMesh ground_mesh(double half_m, int cells);
// An occluder's mesh in its base frame: its imported mesh, or its box.
sensors::TriangleMesh occluder_mesh(const Occluder& occluder);

}  // namespace bml::scenes
