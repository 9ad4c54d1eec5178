#pragma once
// Joint trajectories as the capture module sees them: one row per frame (or knot),
// one column per scalar coordinate, joint k in columns 3k..3k+2 (world frame, metres).
#include <Eigen/Core>

namespace bml::capture {

// Rows are frames or knots, columns are the 3K coordinates of K joints.
using Trajectory = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Number of joints in a trajectory; throws std::invalid_argument when cols() is not 3K.
int joint_count(const Trajectory& trajectory);

}  // namespace bml::capture
