#pragma once
// Which way a motion clip sets off, and the clip turned about the vertical. Angles are about body
// +Y (up), 0 = body +Z (forward), positive towards body +X.
#include "bml/bodies/motion_clip.hpp"

namespace bml::bodies {

// The direction the root travels over the clip's first second, or, when it moves less than
// 10 cm, the direction the pelvis faces at frame 0.
double initial_heading(const MotionClip& clip);

// The clip turned by `angle` about the vertical through the rest pelvis: root rotations and
// translations (pelvis = rest pelvis + trans, so trans turns as it is).
MotionClip turned(const MotionClip& clip, double angle);

// The clip turned so that it sets off along body +Z.
MotionClip setting_off_forward(const MotionClip& clip);

}  // namespace bml::bodies
