#pragma once
// Motion for the stages and benchmarks that need world-frame joint trajectories:
// seeded synthetic trajectories, or a BVH file retargeted onto the SMPL tree.
#include <bml/bodies/motion_clip.hpp>
#include <bml/capture/compression_study.hpp>
#include <bml/eval/run_config.hpp>
#include <cstdint>
#include <string>
#include <vector>

namespace bml::eval {

// World-frame joint trajectory (T x 72, metres) of an SMPL-convention clip on a rest skeleton.
capture::MotionClip world_joints(const std::string& name, const bodies::MotionClip& motion,
                                 const bodies::Joints& rest);

// Joint trajectories (T x 72, world frame, metres) of the configured motion.
std::vector<capture::MotionClip> load_joint_clips(const MotionSpec& spec, uint64_t seed);

}  // namespace bml::eval
