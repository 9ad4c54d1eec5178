#include "procedural_actions.hpp"

namespace bml::bodies::procedural {
namespace {

constexpr double kGravity = 9.81;

// Times of the jump phases: crouch, push-off, flight, landing.
struct JumpTiming {
  double crouch_end, flight_start, flight_end, land_end;
};

JumpTiming jump_timing(const ActionParams& p) {
  const double flight = 2.0 * std::sqrt(2.0 * p.height / kGravity);
  return {0.4, 0.5, 0.5 + flight, 0.5 + flight + 0.35};
}

// Standing upper body: arms hanging, elbows slightly bent.
UpperPose neutral_upper() {
  UpperPose q;
  q.fill(Quat::Identity());
  q[kLShoulder] = rz(-1.25);
  q[kRShoulder] = rz(1.25);
  q[kLElbow] = ry(-0.25);
  q[kRElbow] = ry(0.25);
  return q;
}

// Slerps one joint of a pose part-way towards a target rotation.
void towards(UpperPose& pose, int joint, const Quat& target, double w) {
  pose[joint] = pose[joint].slerp(std::clamp(w, 0.0, 1.0), target);
}

// Draws in [lo, hi), and with a random sign.
double uniform(Stream& rng, double lo, double hi) {
  return rng.uniform(lo, hi);
}

double signed_uniform(Stream& rng, double lo, double hi) {
  const double v = rng.uniform(lo, hi);
  return rng.bernoulli(0.5) ? v : -v;
}

}  // namespace

bool is_locomotion(Action a) {
  return a == Action::kWalk || a == Action::kJog || a == Action::kRun || a == Action::kTurn ||
         a == Action::kSidestep || a == Action::kWalkBackward;
}

Controls action_controls(const ActionSegment& s, double u) {
  const ActionParams& p = s.params;
  const double dur = s.duration;
  u = std::clamp(u, 0.0, dur);
  Controls c;
  switch (s.action) {
    case Action::kWalk:
    case Action::kJog:
    case Action::kRun:
    case Action::kTurn:
    case Action::kSidestep:
    case Action::kWalkBackward:
      c.loco = 1;
      c.speed = p.speed;
      c.side_speed = p.side_speed;
      c.turn_rate = p.turn_rate;
      c.cadence = p.cadence;
      c.duty = s.action == Action::kJog ? 0.42 : s.action == Action::kRun ? 0.36 : 0.62;
      c.lift = s.action == Action::kJog ? 0.09 : s.action == Action::kRun ? 0.13 : 0.06;
      c.lean = 0.04 * p.speed;
      break;
    case Action::kIdle:
      c.sway = 0.015 * std::sin(2 * kPi * 0.3 * u);
      break;
    case Action::kJump: {
      const JumpTiming j = jump_timing(p);
      if (u < j.crouch_end) {
        c.drop = p.depth * smoothstep(u / j.crouch_end);
      } else if (u < j.flight_start) {
        c.drop = p.depth * (1 - smoothstep((u - j.crouch_end) / (j.flight_start - j.crouch_end)));
      } else if (u < j.flight_end) {
        const double tau = u - j.flight_start, v0 = kGravity * (j.flight_end - j.flight_start) / 2;
        c.flight = std::max(0.0, v0 * tau - 0.5 * kGravity * tau * tau);
      } else {
        c.drop = 0.6 * p.depth *
                 std::sin(kPi * std::clamp((u - j.flight_end) / (j.land_end - j.flight_end), 0.0, 1.0));
      }
      c.lean = 2.0 * c.drop;
      break;
    }
    case Action::kSquat:
      c.drop = p.depth * envelope(u, dur, 0.9);
      c.lean = 1.2 * c.drop;
      break;
    case Action::kPickUp: {
      const double e = envelope(u, dur, 1.0);
      c.drop = p.depth * e;
      c.lean = 1.1 * e;
      break;
    }
    case Action::kSitStand: {
      const double e = envelope(u, dur, 1.3);
      c.drop = p.depth * e;
      c.back = 0.55 * p.depth * e;
      // Leaning forward while going down and getting up, upright when seated.
      c.lean = 0.15 * e + 0.45 * std::sin(kPi * e);
      break;
    }
    case Action::kKick:
      c.kick = std::pow(std::sin(kPi * std::clamp((u - 0.3) / (dur - 0.6), 0.0, 1.0)), 2);
      c.kick_lift = p.height * c.kick;
      c.lean = -0.15 * c.kick;
      break;
    case Action::kWave:
    case Action::kReach:
    case Action::kPunch:
      break;
  }
  return c;
}

UpperPose action_upper(const ActionSegment& s, double u, double phase) {
  const ActionParams& p = s.params;
  const double dur = s.duration;
  u = std::clamp(u, 0.0, dur);
  UpperPose q = neutral_upper();
  const double c = std::cos(2 * kPi * phase);
  switch (s.action) {
    case Action::kWalk:
    case Action::kJog:
    case Action::kRun:
    case Action::kTurn:
    case Action::kSidestep:
    case Action::kWalkBackward: {
      // Arms swing against the legs; elbows bend more the faster the gait.
      const double a = p.arm_amplitude;
      const double elbow = 0.25 + 0.3 * std::max(0.0, p.speed - 1.0);
      q[kLShoulder] = rx(a * c) * rz(-1.25);
      q[kRShoulder] = rx(-a * c) * rz(1.25);
      q[kLElbow] = ry(-elbow - 0.15 * a * (1 + c));
      q[kRElbow] = ry(elbow + 0.15 * a * (1 - c));
      break;
    }
    case Action::kIdle:
      break;
    case Action::kJump: {
      const JumpTiming j = jump_timing(p);
      const double back = smoothstep(u / j.crouch_end) * (1 - smoothstep((u - j.crouch_end) / 0.15));
      const double up = smoothstep((u - j.crouch_end) / 0.2) * (1 - smoothstep((u - j.flight_end) / 0.35));
      towards(q, kLShoulder, rx(0.7) * rz(-1.25), back);
      towards(q, kRShoulder, rx(0.7) * rz(1.25), back);
      towards(q, kLShoulder, ry(-1.2) * rz(-0.6), up);
      towards(q, kRShoulder, ry(1.2) * rz(0.6), up);
      break;
    }
    case Action::kSquat: {
      const double e = envelope(u, dur, 0.9);
      towards(q, kLShoulder, ry(-1.45), e);
      towards(q, kRShoulder, ry(1.45), e);
      break;
    }
    case Action::kPickUp: {
      const double e = envelope(u, dur, 1.0);
      towards(q, kLShoulder, rx(-p.arm_amplitude) * rz(-1.35), e);
      towards(q, kRShoulder, rx(-p.arm_amplitude) * rz(1.35), e);
      break;
    }
    case Action::kWave: {
      const double e = envelope(u, dur, 0.6);
      towards(q, kRShoulder, rz(-0.35) * rx(-kPi / 2), e);
      towards(q, kRElbow, ry(1.3 + p.arm_amplitude * std::sin(2 * kPi * p.cadence * u)), e);
      break;
    }
    case Action::kReach: {
      const double e = envelope(u, dur, 0.8);
      towards(q, kRShoulder, rx(-p.arm_amplitude) * ry(1.45), e);
      towards(q, kRElbow, ry(0.05), e);
      towards(q, kRCollar, ry(0.15), e);
      break;
    }
    case Action::kPunch: {
      const double e = envelope(u, dur, 0.5);
      // Guard, then alternating straight punches.
      const double left = std::pow(std::max(0.0, std::sin(2 * kPi * p.cadence * u)), 3);
      const double right = std::pow(std::max(0.0, -std::sin(2 * kPi * p.cadence * u)), 3);
      towards(q, kLShoulder, ry(-0.9) * rz(-1.0), e);
      towards(q, kRShoulder, ry(0.9) * rz(1.0), e);
      towards(q, kLElbow, ry(-2.0), e);
      towards(q, kRElbow, ry(2.0), e);
      towards(q, kLShoulder, ry(-1.5), e * left);
      towards(q, kRShoulder, ry(1.5), e * right);
      towards(q, kLElbow, ry(-0.05), e * left);
      towards(q, kRElbow, ry(0.05), e * right);
      break;
    }
    case Action::kKick: {
      const double e = envelope(u, dur, 0.4);
      towards(q, kLShoulder, rz(-0.8), e);
      towards(q, kRShoulder, rz(0.8), e);
      break;
    }
    case Action::kSitStand: {
      const double e = envelope(u, dur, 1.3);
      const double bend = std::sin(kPi * e);
      towards(q, kLShoulder, ry(-1.0) * rz(-0.8), bend);
      towards(q, kRShoulder, ry(1.0) * rz(0.8), bend);
      break;
    }
  }
  return q;
}

// Parameters and duration of one segment, from the action's distributions.
ActionSegment sample_segment(Action a, Stream& rng) {
  ActionSegment s;
  s.action = a;
  ActionParams& p = s.params;
  switch (a) {
    case Action::kWalk:
      p.speed = uniform(rng, 1.0, 1.5), p.cadence = uniform(rng, 1.75, 2.05);
      p.arm_amplitude = uniform(rng, 0.2, 0.45), s.duration = uniform(rng, 2.5, 5.0);
      break;
    case Action::kJog:
      p.speed = uniform(rng, 2.0, 2.8), p.cadence = uniform(rng, 2.5, 2.9);
      p.arm_amplitude = uniform(rng, 0.35, 0.6), s.duration = uniform(rng, 2.5, 4.5);
      break;
    case Action::kRun:
      p.speed = uniform(rng, 3.0, 4.0), p.cadence = uniform(rng, 2.8, 3.2);
      p.arm_amplitude = uniform(rng, 0.5, 0.8), s.duration = uniform(rng, 2.0, 4.0);
      break;
    case Action::kTurn:
      p.speed = uniform(rng, 0.0, 0.2), p.cadence = uniform(rng, 1.6, 1.9);
      p.turn_rate = signed_uniform(rng, 0.8, 1.6), p.arm_amplitude = 0.1;
      s.duration = uniform(rng, 1.5, 2.5);
      break;
    case Action::kSidestep:
      p.side_speed = signed_uniform(rng, 0.35, 0.6), p.cadence = uniform(rng, 1.5, 1.8);
      p.arm_amplitude = 0.05, s.duration = uniform(rng, 1.5, 3.0);
      break;
    case Action::kWalkBackward:
      p.speed = -uniform(rng, 0.5, 0.85), p.cadence = uniform(rng, 1.5, 1.8);
      p.arm_amplitude = uniform(rng, 0.1, 0.25), s.duration = uniform(rng, 2.0, 3.5);
      break;
    case Action::kJump:
      p.depth = uniform(rng, 0.12, 0.2), p.height = uniform(rng, 0.12, 0.3);
      s.duration = jump_timing(p).land_end + uniform(rng, 0.4, 0.8);
      break;
    case Action::kSquat:
      p.depth = uniform(rng, 0.3, 0.42), s.duration = uniform(rng, 2.5, 3.5);
      break;
    case Action::kPickUp:
      p.depth = uniform(rng, 0.25, 0.38), p.arm_amplitude = uniform(rng, 0.5, 0.9);
      s.duration = uniform(rng, 2.8, 3.8);
      break;
    case Action::kWave:
      p.arm_amplitude = uniform(rng, 0.3, 0.55), p.cadence = uniform(rng, 1.5, 2.5);
      s.duration = uniform(rng, 2.0, 3.0);
      break;
    case Action::kReach:
      p.arm_amplitude = uniform(rng, -0.3, 0.8), s.duration = uniform(rng, 2.0, 3.0);
      break;
    case Action::kKick:
      p.height = uniform(rng, 0.3, 0.55), s.duration = uniform(rng, 1.5, 2.0);
      break;
    case Action::kPunch:
      p.cadence = uniform(rng, 1.0, 1.6), s.duration = uniform(rng, 2.0, 3.0);
      break;
    case Action::kSitStand:
      p.depth = uniform(rng, 0.4, 0.48), s.duration = uniform(rng, 4.0, 6.0);
      break;
    case Action::kIdle:
      s.duration = uniform(rng, 1.5, 3.0);
      break;
  }
  p.step_length = p.cadence > 0 && is_locomotion(a) ? std::hypot(p.speed, p.side_speed) / p.cadence : 0.0;
  return s;
}

Action draw_action(Stream& rng) {
  static constexpr Action kLoco[] = {Action::kWalk, Action::kWalk,         Action::kWalk,    Action::kWalk,
                                     Action::kJog,  Action::kJog,          Action::kRun,     Action::kTurn,
                                     Action::kTurn, Action::kWalkBackward, Action::kSidestep};
  static constexpr Action kOther[] = {Action::kIdle,   Action::kJump,  Action::kSquat,
                                      Action::kPickUp, Action::kWave,  Action::kReach,
                                      Action::kKick,   Action::kPunch, Action::kSitStand};
  if (rng.bernoulli(0.5)) return kLoco[rng.below(std::size(kLoco))];
  return kOther[rng.below(std::size(kOther))];
}

}  // namespace bml::bodies::procedural
