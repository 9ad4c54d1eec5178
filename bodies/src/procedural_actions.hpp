#pragma once
// The action library of the procedural motion generator (private to bodies):
// per action, its parameter distributions, the body's scalar controls over the
// action's time (speed, crouch, flight, kick, lean ...) and its upper-body pose.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "bml/bodies/procedural_motion.hpp"
#include "bml/core/rng.hpp"

namespace bml::bodies::procedural {

using Quat = Eigen::Quaterniond;
using Vec3 = Eigen::Vector3d;

inline constexpr double kPi = M_PI;

// SMPL joint indices used here.
enum J : int {
  kPelvis = 0,
  kLHip = 1,
  kRHip = 2,
  kSpine1 = 3,
  kLKnee = 4,
  kRKnee = 5,
  kSpine2 = 6,
  kLAnkle = 7,
  kRAnkle = 8,
  kSpine3 = 9,
  kLFoot = 10,
  kRFoot = 11,
  kNeck = 12,
  kLCollar = 13,
  kRCollar = 14,
  kHead = 15,
  kLShoulder = 16,
  kRShoulder = 17,
  kLElbow = 18,
  kRElbow = 19,
  kLWrist = 20,
  kRWrist = 21,
  kLHand = 22,
  kRHand = 23
};
inline constexpr int kHip[2] = {kLHip, kRHip}, kKnee[2] = {kLKnee, kRKnee}, kAnkle[2] = {kLAnkle, kRAnkle},
                     kFoot[2] = {kLFoot, kRFoot};

inline Quat rx(double a) {
  return Quat(Eigen::AngleAxisd(a, Vec3::UnitX()));
}
inline Quat ry(double a) {
  return Quat(Eigen::AngleAxisd(a, Vec3::UnitY()));
}
inline Quat rz(double a) {
  return Quat(Eigen::AngleAxisd(a, Vec3::UnitZ()));
}
inline double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}
// 0 -> 1 over `ramp` seconds after 0 and 1 -> 0 over `ramp` seconds before `dur`.
inline double envelope(double u, double dur, double ramp) {
  return smoothstep(u / ramp) * smoothstep((dur - u) / ramp);
}

bool is_locomotion(Action a);

// Scalar controls of the body at one instant, blended between actions.
struct Controls {
  double loco = 0;  // 1 while stepping, 0 while standing
  double speed = 0, side_speed = 0, turn_rate = 0;
  double cadence = 1.7, duty = 0.65, lift = 0.05;
  double drop = 0, back = 0, flight = 0, kick = 0, kick_lift = 0, lean = 0, sway = 0;

  Controls blend(const Controls& o, double w) const {
    auto mix = [w](double a, double b) { return a + w * (b - a); };
    Controls c;
    c.loco = mix(loco, o.loco);
    c.speed = mix(speed, o.speed);
    c.side_speed = mix(side_speed, o.side_speed);
    c.turn_rate = mix(turn_rate, o.turn_rate);
    c.cadence = mix(cadence, o.cadence);
    c.duty = mix(duty, o.duty);
    c.lift = mix(lift, o.lift);
    c.drop = mix(drop, o.drop);
    c.back = mix(back, o.back);
    c.flight = mix(flight, o.flight);
    c.kick = mix(kick, o.kick);
    c.kick_lift = mix(kick_lift, o.kick_lift);
    c.lean = mix(lean, o.lean);
    c.sway = mix(sway, o.sway);
    return c;
  }
};

// Local rotations of the upper body (spine, neck, head, arms); lower joints unused.
using UpperPose = std::array<Quat, kNumJoints>;

// Controls and upper-body pose of a segment at its local time u (clamped to the
// segment); `phase` is the gait phase (cycles) that arm swings follow.
Controls action_controls(const ActionSegment& s, double u);
UpperPose action_upper(const ActionSegment& s, double u, double phase);

// A segment of the action with its parameters and duration drawn from its distributions.
ActionSegment sample_segment(Action a, Stream& rng);
// An action drawn from the library (half locomotion, half the others).
Action draw_action(Stream& rng);

}  // namespace bml::bodies::procedural
