#pragma once
// The embedded procedural motion library: a timeline of actions (locomotion,
// jumps, squats, gestures, sitting ...) with parameters drawn from seeded
// distributions, blended over smooth transitions, along a path (straight,
// curved, or a random walk inside an area). Legs are driven by explicit foot
// plants: a gait phase schedules stance and swing per foot, each stance has a
// fixed footprint on the ground, and an analytic two-bone IK places the leg, so
// that feet neither slide nor sink during contact. The output is a pure
// function of (options, seed, index).
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "bml/bodies/motion_clip.hpp"

namespace bml::bodies {

enum class Action {
  kIdle,
  kWalk,
  kJog,
  kRun,
  kTurn,
  kSidestep,
  kWalkBackward,
  kJump,
  kSquat,
  kPickUp,
  kWave,
  kReach,
  kKick,
  kPunch,
  kSitStand,
};
inline constexpr int kNumActions = 15;

// "idle", "walk", "jog", "run", "turn", "sidestep", "walk_backward", "jump",
// "squat", "pick_up", "wave", "reach", "kick", "punch", "sit_stand".
std::string_view action_name(Action action);
// The action of a name; InputError listing the names otherwise.
Action parse_action(std::string_view name);

enum class PathKind { kStraight, kCurved, kRandomWalk };
std::string_view path_name(PathKind path);
PathKind parse_path(std::string_view name);

// Parameters of one action, drawn per segment from the action's distribution.
struct ActionParams {
  double speed = 0.0;          // m/s along the heading (negative: backwards)
  double side_speed = 0.0;     // m/s to the subject's left
  double cadence = 0.0;        // steps per second, or repetitions per second of a gesture
  double step_length = 0.0;    // metres per step (speed / cadence)
  double turn_rate = 0.0;      // rad/s of the heading
  double arm_amplitude = 0.0;  // rad of arm swing or gesture size
  double depth = 0.0;          // metres of crouch (squat, pick-up, sit, jump)
  double height = 0.0;         // metres of jump height or kick height
};

struct ActionSegment {
  Action action = Action::kIdle;
  double start = 0.0;  // seconds
  double duration = 0.0;
  ActionParams params;
};

struct ProceduralOptions {
  double fps = 30.0;
  double duration = 10.0;       // seconds
  std::vector<Action> actions;  // the sequence to play; empty draws one from the library
  PathKind path = PathKind::kRandomWalk;
  double area_radius = 4.0;  // random walks steer back inside this circle (m)
  double transition = 0.5;   // seconds of blending between actions
  Joints rest_joints = reference_rest_joints();
  double foot_joint_height = kFootJointHeight;  // foot joints above the sole (m)
};

struct ProceduralMotion {
  MotionClip clip;
  std::vector<ActionSegment> segments;
  // Per frame, whether the left (col 0) and right (col 1) foot is planted.
  Eigen::Matrix<bool, Eigen::Dynamic, 2> contact;
};

// InputError naming the option unless fps, duration, area and transition are sane.
void validate_options(const ProceduralOptions& options);

ProceduralMotion procedural_motion(const ProceduralOptions& options, uint64_t seed, uint64_t index);

}  // namespace bml::bodies
