#pragma once
// AMASS-style SMPL motion archives (.npz): poses [T, 72 | 156 | 165] (SMPL,
// SMPL-H or SMPL-X layouts; the 22 body joints are kept, SMPL's two hand
// joints come from SMPL poses only), trans [T, 3], betas [B], and
// mocap_framerate (or mocap_frame_rate). AMASS is Z-up; the clip is turned into
// the SMPL Y-up body frame. Every fault is a one-line InputError naming the
// file and the array.
#include <filesystem>
#include <vector>

#include "bml/bodies/motion_clip.hpp"

namespace bml::bodies {

struct AmassOptions {
  bool z_up = true;                              // the archive's world is Z-up (AMASS); false: already Y-up
  double fps = 0.0;                              // resample to this rate; 0 keeps the archive's
  Joints rest_joints = reference_rest_joints();  // pelvis offset for the up-axis turn
};

MotionClip load_amass(const std::filesystem::path& path, const AmassOptions& options = {});

// Writes a clip as an SMPL-convention archive: poses [T, 72], trans [T, 3],
// betas [10 or more], joints [T, 24, 3] (for the given rest skeleton), fps and
// mocap_framerate (scalars), all float64, Y-up body frame.
void save_smpl_npz(const std::filesystem::path& path, const MotionClip& clip, const Joints& rest_joints);

}  // namespace bml::bodies
