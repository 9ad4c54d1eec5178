#pragma once
// Resample (method doc §6): a Bézier chain moved onto other knots by exact subdivision,
// as a fixed linear map W on the stacked control points (index 3i + {0: J, 1: C_in, 2: C_out}).
// With nested knots the resampled chain is the same curve.
#include <Eigen/Core>

#include "bml/capture/bezier_chain.hpp"

namespace bml::capture {

// W (3 M_f x 3 M_c) from a chain on `coarse_knots` to one on `target_knots`. Positions and
// one-sided handles come from the coarse segment under each target knot; the unused end
// handles scale the coarse end arms when the end knots coincide.
Eigen::MatrixXd resample_matrix(const Eigen::VectorXd& coarse_knots, const Eigen::VectorXd& target_knots);

// The chain's control points stacked as (3M x C) rows 3i + {0: J, 1: C_in, 2: C_out}.
Trajectory stack_points(const BezierChain& chain);
// The inverse of stack_points on `knots`.
BezierChain unstack_points(const Eigen::VectorXd& knots, const Trajectory& stacked);

// Applies W to a chain; `target_knots` must be those W was built for.
BezierChain resample(const BezierChain& coarse, const Eigen::MatrixXd& w,
                     const Eigen::VectorXd& target_knots);
BezierChain resample(const BezierChain& coarse, const Eigen::VectorXd& target_knots);

}  // namespace bml::capture
