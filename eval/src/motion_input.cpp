#include "bml/eval/motion_input.hpp"

#include <bml/bodies/frames.hpp>
#include <bml/bodies/motion_clip.hpp>
#include <bml/bodies/procedural_motion.hpp>
#include <bml/bodies/retarget.hpp>
#include <bml/capture/synthetic_motion.hpp>

#include "bml/core/error.hpp"

namespace bml::eval {

capture::MotionClip world_joints(const std::string& name, const bodies::MotionClip& motion,
                                 const bodies::Joints& rest) {
  const auto joints = bodies::clip_joints(motion, rest);
  // Joint positions in the world frame, one row of 3K coordinates per frame.
  capture::MotionClip clip{name, motion.fps,
                           capture::Trajectory(static_cast<int>(joints.size()), 3 * bodies::kNumJoints)};
  for (size_t t = 0; t < joints.size(); ++t)
    for (int k = 0; k < bodies::kNumJoints; ++k)
      clip.joints.block<1, 3>(static_cast<int>(t), 3 * k) =
          bodies::body_to_world(Eigen::Vector3d(joints[t].row(k).transpose())).transpose();
  return clip;
}

std::vector<capture::MotionClip> load_joint_clips(const MotionSpec& spec, uint64_t seed) {
  std::vector<capture::MotionClip> clips;
  if (spec.source == "synthetic") {
    capture::SyntheticMotionOptions o;
    o.frames = spec.frames;
    if (spec.fps > 0) o.fps = spec.fps;
    for (int i = 0; i < spec.clips; ++i)
      clips.push_back({"synthetic_" + std::to_string(i), o.fps,
                       capture::synthetic_motion(o, seed, static_cast<uint64_t>(i))});
    return clips;
  }
  if (spec.source == "procedural") {
    bodies::ProceduralOptions o;
    o.fps = spec.fps > 0 ? spec.fps : 30.0;
    o.duration = (spec.frames - 1) / o.fps;
    for (int i = 0; i < spec.clips; ++i)
      clips.push_back(world_joints("procedural_" + std::to_string(i),
                                   bodies::procedural_motion(o, seed, static_cast<uint64_t>(i)).clip,
                                   o.rest_joints));
    return clips;
  }
  if (spec.file.empty()) throw InputError("motion.file: needed for source '" + spec.source + "'");
  bodies::RetargetOptions options;
  options.fps = spec.fps;
  const bodies::RetargetResult r = bodies::load_bvh_motion(spec.file.resolved, options);
  clips.push_back(world_joints(spec.file.resolved.stem().string(), r.clip, options.rest_joints));
  return clips;
}

}  // namespace bml::eval
