#pragma once
// Triangle meshes from implicit functions: the zero set of a scalar field
// sampled on a regular grid, cut into Freudenthal tetrahedra (six per cell,
// all sharing the cell's main diagonal, so neighbouring cells agree on every
// face). The result is a closed 2-manifold whenever the field is positive on
// the grid boundary. Faces are counter-clockwise seen from outside (f > 0).
#include <Eigen/Geometry>
#include <functional>

#include "bml/bodies/skinning.hpp"

namespace bml::bodies::detail {

struct TriangleMesh {
  Vertices vertices;
  Faces faces;
};

// Polygonises {p : field(p) = 0} inside `box` with grid step `spacing`.
// `field` must be thread-safe; it is evaluated in parallel, the output is
// independent of the thread count.
TriangleMesh marching_tetrahedra(const std::function<double(const Eigen::Vector3d&)>& field,
                                 const Eigen::AlignedBox3d& box, double spacing);

// Drops every connected component but the one with the most faces, and
// vertices no face uses.
void keep_largest_component(TriangleMesh& mesh);

}  // namespace bml::bodies::detail
