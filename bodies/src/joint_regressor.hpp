#pragma once
// Joint regressors built from a mesh and its skeleton: for each joint, a ring
// of surface vertices around it (in a slab across its bone, on its own or
// neighbouring parts), weighted so that their weighted mean is exactly the
// joint (the smallest change from uniform weights). Joints so regressed
// follow the surface when the shape changes.
#include "bml/bodies/skinning.hpp"

namespace bml::bodies::detail {

SparseRows ring_joint_regressor(const Vertices& vertices, const std::vector<int>& parts,
                                const Joints& joints);

// The part of each vertex: its largest skin weight.
std::vector<int> dominant_parts(const SparseRows& weights);

}  // namespace bml::bodies::detail
