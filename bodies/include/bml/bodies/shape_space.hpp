#pragma once
// The open body's shape space: beta has kNumBetas coefficients, each with one
// documented meaning. beta = 0 is an average adult (1.70 m); a coefficient of
// +1 changes its feature by the amount given in kShapeCoefficients, linearly
// (the blend shapes are linear, like SMPL's). The sampler draws plausible
// adults (stature about 1.50-1.93 m).
#include <Eigen/Core>
#include <array>
#include <string_view>

#include "bml/core/rng.hpp"

namespace bml::bodies {

inline constexpr int kNumBetas = 12;

// Stature of the open body at beta = 0, sole to crown (metres).
inline constexpr double kMeanStature = 1.70;

struct ShapeCoefficient {
  std::string_view name;
  std::string_view meaning;  // what +1 does
};

inline constexpr std::array<ShapeCoefficient, kNumBetas> kShapeCoefficients = {{
    {"stature", "+9 cm standing height: every length x1.053, girths x1.026"},
    {"mass", "heavier build: girth of torso x1.10, limbs x1.08, neck x1.06"},
    {"shoulder_width", "+2.5 cm per side between the collar and the shoulder, wider upper chest"},
    {"hip_width", "+1 cm per side between the hip joints, pelvis and buttocks x1.12 wider"},
    {"leg_torso_ratio", "legs x1.05 longer, torso and neck shorter so that stature stays about equal"},
    {"arm_length", "upper arm, forearm and hand x1.06 longer"},
    {"head_size", "head x1.06 larger in every direction"},
    {"chest_depth", "chest (spine2, spine3) x1.10 deeper front to back"},
    {"belly", "abdomen and lower back x1.12 wider and deeper"},
    {"muscularity", "thighs, calves, upper arms and forearms x1.10 thicker"},
    {"neck_length", "neck x1.15 longer"},
    {"foot_size", "feet x1.07 larger"},
}};

// A plausible adult shape: each coefficient standard normal, truncated to
// [-2.2, 2.5] for stature and [-2.5, 2.5] otherwise, drawn in index order
// from `stream` (so the result is a pure function of its seed and name).
Eigen::VectorXd sample_beta(Stream& stream);

// Standing height of a rest mesh: the extent of its vertices along Y.
double stature(const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& rest_vertices);

}  // namespace bml::bodies
