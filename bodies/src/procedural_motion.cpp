#include "bml/bodies/procedural_motion.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "bml/core/error.hpp"
#include "bml/core/rng.hpp"
#include "procedural_actions.hpp"
#include "procedural_legs.hpp"

namespace bml::bodies {
namespace {

using namespace procedural;

constexpr std::array<std::string_view, kNumActions> kActionNames = {
    "idle",  "walk",    "jog",  "run",   "turn", "sidestep", "walk_backward", "jump",
    "squat", "pick_up", "wave", "reach", "kick", "punch",    "sit_stand"};

double wrap_angle(double a) {
  return std::remainder(a, 2 * kPi);
}
Vec3 heading_forward(double psi) {
  return {std::sin(psi), 0, std::cos(psi)};
}
Vec3 heading_left(double psi) {
  return {std::cos(psi), 0, -std::sin(psi)};
}

std::vector<ActionSegment> plan_segments(const ProceduralOptions& o, Stream rng) {
  std::vector<ActionSegment> out;
  double t = 0;
  size_t next = 0;
  while (t < o.duration) {
    const Action a = o.actions.empty() ? draw_action(rng) : o.actions[next++ % o.actions.size()];
    ActionSegment s = sample_segment(a, rng);
    s.start = t;
    t += s.duration;
    out.push_back(s);
  }
  return out;
}

// Per foot: contact intervals [first, last] of frames and their footprints.
struct Footprint {
  int first = 0, last = 0;
  Vec3 ball = Vec3::Zero();  // position of the foot (ball) joint
  double yaw = 0;
};

// Everything the generator computes per frame, stage by stage.
struct Plan {
  explicit Plan(const ProceduralOptions& options) : o(options) {}
  const ProceduralOptions& o;
  std::vector<ActionSegment> segments;
  int frames = 0;
  double dt = 0.0;
  std::vector<Controls> ctl;       // blended controls
  std::vector<int> seg_of;         // segment of each frame
  std::vector<double> psi, phase;  // heading (rad) and gait phase (cycles)
  std::vector<Vec3> ground;        // root point on the ground
  std::array<std::vector<Footprint>, 2> prints;
  std::vector<std::array<Vec3, 2>> ball;  // foot (ball) joint targets
  std::vector<std::array<Eigen::Matrix3d, 2>> foot_rot;
  Eigen::Matrix<bool, Eigen::Dynamic, 2> contact;
  std::vector<Vec3> pelvis;
  std::vector<Eigen::Matrix3d> pelvis_rot;
};

// Leg and pelvis geometry of the rest skeleton.
struct LegGeometry {
  double pelvis_height = 0.0;  // standing pelvis above the sole
  Vec3 rest_thigh[2], rest_shin[2], ankle_to_ball[2], pelvis_to_hip[2];
};

LegGeometry leg_geometry(const Joints& rest, const ProceduralOptions& o) {
  LegGeometry g;
  const double sole = 0.5 * (rest(kLFoot, 1) + rest(kRFoot, 1)) - o.foot_joint_height;
  g.pelvis_height = rest(kPelvis, 1) - sole;
  for (int s = 0; s < 2; ++s) {
    g.rest_thigh[s] = (rest.row(kKnee[s]) - rest.row(kHip[s])).transpose();
    g.rest_shin[s] = (rest.row(kAnkle[s]) - rest.row(kKnee[s])).transpose();
    g.ankle_to_ball[s] = (rest.row(kFoot[s]) - rest.row(kAnkle[s])).transpose();
    g.pelvis_to_hip[s] = (rest.row(kHip[s]) - rest.row(kPelvis)).transpose();
  }

  return g;
}

// Controls per frame, blended across segment boundaries.
void blend_controls(Plan& p) {
  const ProceduralOptions& o = p.o;
  const int frames = p.frames;
  const double dt = p.dt;
  auto& ctl = p.ctl;
  auto& seg_of = p.seg_of;
  ctl.assign(frames, Controls{});
  seg_of.assign(frames, 0);
  size_t seg = 0;
  for (int t = 0; t < frames; ++t) {
    const double time = t * dt;
    while (seg + 1 < p.segments.size() && time >= p.segments[seg + 1].start) ++seg;
    seg_of[t] = static_cast<int>(seg);
    const ActionSegment& cur = p.segments[seg];
    ctl[t] = action_controls(cur, time - cur.start);
    if (seg > 0 && time - cur.start < o.transition) {
      const ActionSegment& prev = p.segments[seg - 1];
      const double w = smoothstep((time - cur.start) / o.transition);
      ctl[t] = action_controls(prev, time - prev.start).blend(ctl[t], w);
    }
  }
}

// Root path on the ground (heading and position) and the gait phase.
void integrate_path(Plan& p, Stream path_rng) {
  const ProceduralOptions& o = p.o;
  const int frames = p.frames;
  const double dt = p.dt;
  const auto& ctl = p.ctl;
  const auto& seg_of = p.seg_of;
  auto& psi = p.psi;
  auto& phase = p.phase;
  auto& ground = p.ground;
  psi.assign(frames, 0.0);
  phase.assign(frames, 0.0);
  ground.assign(frames, Vec3::Zero());
  const double curve_radius = path_rng.uniform(3.0, 8.0);
  const double wobble_phase[2] = {path_rng.uniform(0, 2 * kPi), path_rng.uniform(0, 2 * kPi)};
  std::vector<int> curve_sign(p.segments.size());
  for (auto& s : curve_sign) s = path_rng.bernoulli(0.5) ? 1 : -1;
  double heading = path_rng.uniform(-kPi, kPi), ph = 0.0;
  Vec3 pos = Vec3::Zero();
  for (int t = 0; t < frames; ++t) {
    const Controls& c = ctl[t];
    psi[t] = heading;
    ground[t] = pos;
    phase[t] = ph;
    // Heading: the action's own turning plus the path's.
    double yaw_rate = c.turn_rate;
    const double time = t * dt;
    if (o.path == PathKind::kCurved) {
      yaw_rate += c.loco * curve_sign[seg_of[t]] * c.speed / curve_radius;
    } else if (o.path == PathKind::kRandomWalk) {
      yaw_rate += c.loco * (0.35 * std::sin(0.7 * time + wobble_phase[0]) +
                            0.25 * std::sin(1.9 * time + wobble_phase[1]));
      const double r = pos.norm();
      if (r > 0.6 * o.area_radius) {
        const double to_centre = std::atan2(-pos.x(), -pos.z());
        yaw_rate +=
            c.loco * 2.0 * std::min(1.0, (r / o.area_radius - 0.6) / 0.4) * wrap_angle(to_centre - heading);
      }
    }
    heading += yaw_rate * dt;
    pos += dt * (c.speed * heading_forward(heading) + c.side_speed * heading_left(heading));
    // Gait phase: advance while stepping; when standing, finish the step into double support.
    const double frac = ph - std::floor(ph);
    const bool double_support = c.duty > 0.5 && ((frac < c.duty - 0.5) || (frac >= 0.5 && frac < c.duty));
    if (c.loco >= 0.5 || !double_support) ph += 0.5 * std::max(c.cadence, 1.6) * dt;
  }
}

// Stance per foot from the phase; each stance interval gets one footprint.
void plan_footprints(Plan& p) {
  const ProceduralOptions& o = p.o;
  const Joints& rest = o.rest_joints;
  const int frames = p.frames;
  const auto& ctl = p.ctl;
  const auto& psi = p.psi;
  const auto& phase = p.phase;
  const auto& ground = p.ground;
  auto& prints = p.prints;
  auto in_stance = [&](int t, int side) {
    const double f = phase[t] + (side == 1 ? 0.5 : 0.0);
    return f - std::floor(f) < ctl[t].duty;
  };
  const double lateral[2] = {rest(kLFoot, 0) - rest(kPelvis, 0), rest(kRFoot, 0) - rest(kPelvis, 0)};
  const double ahead = 0.5 * (rest(kLFoot, 2) + rest(kRFoot, 2)) - rest(kPelvis, 2);
  for (int side = 0; side < 2; ++side) {
    for (int t = 0; t < frames;) {
      if (!in_stance(t, side)) {
        ++t;
        continue;
      }
      int end = t;
      while (end + 1 < frames && in_stance(end + 1, side)) ++end;
      // Place the foot where the root is halfway along its travel during the stance, so
      // that reach is balanced before and after (a halted stance included).
      std::vector<double> travel(1, 0.0);
      for (int u = t + 1; u <= end; ++u) travel.push_back(travel.back() + (ground[u] - ground[u - 1]).norm());
      int mid = t;
      while (mid < end && travel[mid - t] < 0.5 * travel.back()) ++mid;
      if (travel.back() < 1e-6) mid = (t + end) / 2;
      Footprint f;
      f.first = t;
      f.last = end;
      f.yaw = psi[mid];
      f.ball = ground[mid] + lateral[side] * heading_left(psi[mid]) + ahead * heading_forward(psi[mid]);
      f.ball.y() = o.foot_joint_height;
      prints[side].push_back(f);
      t = end + 1;
    }
  }
}

// Per frame and foot: ball target, foot orientation and whether it is planted.
void track_feet(Plan& p) {
  const int frames = p.frames;
  const auto& ctl = p.ctl;
  const auto& prints = p.prints;
  auto& ball = p.ball;
  auto& foot_rot = p.foot_rot;
  auto& contact = p.contact;
  ball.resize(frames);
  foot_rot.resize(frames);
  contact.resize(frames, 2);
  for (int side = 0; side < 2; ++side) {
    const auto& fp = prints[side];
    size_t k = 0;
    for (int t = 0; t < frames; ++t) {
      while (k < fp.size() && fp[k].last < t) ++k;
      const Controls& c = ctl[t];
      Vec3 b;
      double yaw, pitch = 0.0;
      bool planted = false;
      if (k < fp.size() && fp[k].first <= t) {
        // Planted; the heel lifts late in a moving stance (toe-off).
        b = fp[k].ball;
        yaw = fp[k].yaw;
        const double progress = (t - fp[k].first + 1.0) / (fp[k].last - fp[k].first + 2.0);
        pitch = c.loco * std::min(1.0, 0.3 + 0.25 * std::fabs(c.speed)) * 0.5 *
                smoothstep((progress - 0.55) / 0.45);
        planted = true;
      } else if (k == 0 || k >= fp.size()) {
        const Footprint f = fp.empty() ? Footprint{} : fp[k == 0 ? 0 : fp.size() - 1];
        b = f.ball;
        yaw = f.yaw;
      } else {
        // Swing from the previous footprint to the next with a lifted arc.
        const Footprint &a = fp[k - 1], &n = fp[k];
        const double s = (t - a.last) / static_cast<double>(n.first - a.last);
        const double w = smoothstep(s);
        b = a.ball + w * (n.ball - a.ball);
        b.y() += c.lift * std::sin(kPi * s);
        yaw = a.yaw + w * wrap_angle(n.yaw - a.yaw);
        pitch = 0.4 * c.loco * std::max(0.0, 1.0 - 2.0 * s);
      }
      // Jumps lift both feet; a kick swings the right leg forward and up.
      b.y() += c.flight;
      if (side == 1 && c.kick > 0) {
        b += 0.55 * c.kick * heading_forward(yaw) + Vec3(0, c.kick_lift, 0);
      }
      ball[t][side] = b;
      foot_rot[t][side] = (ry(yaw) * rx(pitch)).toRotationMatrix();
      contact(t, side) = planted && c.flight < 0.002 && (side == 0 || c.kick < 0.005);
    }
  }
}

// Pelvis: ground point plus height, sway and the action's drop, lift and backward
// shift, lowered where a planted ankle would be out of reach.
void track_pelvis(Plan& p, const LegGeometry& g) {
  const int frames = p.frames;
  const double dt = p.dt;
  const auto& ctl = p.ctl;
  const auto& psi = p.psi;
  const auto& phase = p.phase;
  const auto& ground = p.ground;
  const auto& ball = p.ball;
  const auto& foot_rot = p.foot_rot;
  auto& pelvis = p.pelvis;
  auto& pelvis_rot = p.pelvis_rot;
  pelvis.resize(frames);
  pelvis_rot.resize(frames);
  std::vector<double> cap(frames, 1e9);
  for (int t = 0; t < frames; ++t) {
    const Controls& c = ctl[t];
    const double yaw_osc = 0.08 * c.loco * std::sin(2 * kPi * phase[t]);
    pelvis_rot[t] = (ry(psi[t] + yaw_osc) * rx(0.15 * c.lean)).toRotationMatrix();
    const double bob = 0.015 * c.loco * std::cos(4 * kPi * phase[t]);
    pelvis[t] = ground[t] + c.sway * heading_left(psi[t]) - c.back * heading_forward(psi[t]);
    pelvis[t].y() = g.pelvis_height - c.drop - 0.02 * c.loco + bob + c.flight;
    // The highest pelvis from which every planted ankle is within reach.
    for (int side = 0; side < 2; ++side) {
      if (!p.contact(t, side)) continue;
      const Vec3 ankle = ball[t][side] - foot_rot[t][side] * g.ankle_to_ball[side];
      const Vec3 hip_offset = pelvis_rot[t] * g.pelvis_to_hip[side];
      const double reach = 0.995 * (g.rest_thigh[side].norm() + g.rest_shin[side].norm());
      const Vec3 hip_flat(pelvis[t].x() + hip_offset.x(), 0, pelvis[t].z() + hip_offset.z());
      const double horizontal = std::hypot(hip_flat.x() - ankle.x(), hip_flat.z() - ankle.z());
      const double vertical = std::sqrt(std::max(0.0, reach * reach - horizontal * horizontal));
      cap[t] = std::min(cap[t], ankle.y() + vertical - hip_offset.y());
    }
  }
  // Lower the pelvis under the cap, with bounded vertical speed so no kink appears.
  std::vector<double> height(frames);
  for (int t = 0; t < frames; ++t) height[t] = std::min(pelvis[t].y(), cap[t]);
  const double max_rate = 0.6 * dt;
  for (int t = 1; t < frames; ++t) height[t] = std::min(height[t], height[t - 1] + max_rate);
  for (int t = frames - 2; t >= 0; --t) height[t] = std::min(height[t], height[t + 1] + max_rate);

  for (int t = 0; t < frames; ++t) pelvis[t].y() = height[t];
}

// Joint rotations: legs by IK, upper body blended between actions.
void pose_frames(const Plan& p, const LegGeometry& g, MotionClip& clip) {
  const ProceduralOptions& o = p.o;
  const Joints& rest = o.rest_joints;
  const int frames = p.frames;
  const double dt = p.dt;
  const auto& ctl = p.ctl;
  const auto& seg_of = p.seg_of;
  const auto& phase = p.phase;
  const auto& ball = p.ball;
  const auto& foot_rot = p.foot_rot;
  const auto& pelvis = p.pelvis;
  const auto& pelvis_rot = p.pelvis_rot;
  clip.poses.resize(frames, 3 * kNumJoints);
  clip.trans.resize(frames, 3);
  for (int t = 0; t < frames; ++t) {
    const Controls& c = ctl[t];
    std::array<Eigen::Matrix3d, kNumJoints> local;
    for (auto& m : local) m.setIdentity();
    local[kPelvis] = pelvis_rot[t];

    for (int side = 0; side < 2; ++side) {
      const Vec3 hip = pelvis[t] + pelvis_rot[t] * g.pelvis_to_hip[side];
      const Vec3 ankle = ball[t][side] - foot_rot[t][side] * g.ankle_to_ball[side];
      const Vec3 knee_forward = foot_rot[t][side] * Vec3::UnitZ();
      const procedural::LegPose leg =
          procedural::solve_leg(hip, ankle, knee_forward, g.rest_thigh[side], g.rest_shin[side]);
      local[kHip[side]] = pelvis_rot[t].transpose() * leg.thigh;
      local[kKnee[side]] = leg.thigh.transpose() * leg.shin;
      local[kAnkle[side]] = leg.shin.transpose() * foot_rot[t][side];
      // Toes stay flat on the ground while the heel is up.
      const Eigen::Matrix3d toe =
          c.kick > 0 && side == 1 ? foot_rot[t][side]
                                  : Eigen::Matrix3d(ry(std::atan2((foot_rot[t][side] * Vec3::UnitZ()).x(),
                                                                  (foot_rot[t][side] * Vec3::UnitZ()).z())));
      local[kFoot[side]] = foot_rot[t][side].transpose() * toe;
    }

    // Upper body of the current action, blended from the previous one.
    const int si = seg_of[t];
    const ActionSegment& cur = p.segments[si];
    const double time = t * dt;
    UpperPose up = action_upper(cur, time - cur.start, phase[t]);
    if (si > 0 && time - cur.start < o.transition) {
      const ActionSegment& prev = p.segments[si - 1];
      const UpperPose from = action_upper(prev, time - prev.start, phase[t]);
      const double w = smoothstep((time - cur.start) / o.transition);
      for (int k = 0; k < kNumJoints; ++k) up[k] = from[k].slerp(w, up[k]);
    }
    // Spine carries the lean and counters the pelvis' gait twist; the head stays level.
    const double yaw_osc = 0.08 * c.loco * std::sin(2 * kPi * phase[t]);
    const double lean = 0.85 * c.lean;  // the pelvis tilts by the other 15%
    local[kSpine1] = (rx(0.4 * lean) * ry(-0.4 * yaw_osc) * up[kSpine1]).toRotationMatrix();
    local[kSpine2] = (rx(0.3 * lean) * ry(-0.3 * yaw_osc) * up[kSpine2]).toRotationMatrix();
    local[kSpine3] = (rx(0.3 * lean) * ry(-0.3 * yaw_osc) * up[kSpine3]).toRotationMatrix();
    local[kNeck] = (rx(-0.3 * lean) * up[kNeck]).toRotationMatrix();
    local[kHead] = (rx(-0.25 * lean) * up[kHead]).toRotationMatrix();
    for (int k :
         {kLCollar, kRCollar, kLShoulder, kRShoulder, kLElbow, kRElbow, kLWrist, kRWrist, kLHand, kRHand})
      local[k] = up[k].toRotationMatrix();

    for (int k = 0; k < kNumJoints; ++k)
      clip.poses.row(t).segment<3>(3 * k) = matrix_to_axis_angle(local[k]).transpose();
    clip.trans.row(t) = (pelvis[t] - rest.row(kPelvis).transpose()).transpose();
  }
}

}  // namespace

std::string_view action_name(Action action) {
  return kActionNames[static_cast<int>(action)];
}

Action parse_action(std::string_view name) {
  for (int i = 0; i < kNumActions; ++i)
    if (kActionNames[i] == name) return static_cast<Action>(i);
  std::string all;
  for (auto n : kActionNames) all += (all.empty() ? "" : ", ") + std::string(n);
  throw InputError("unknown action '" + std::string(name) + "' (expected one of " + all + ")");
}

std::string_view path_name(PathKind path) {
  switch (path) {
    case PathKind::kStraight:
      return "straight";
    case PathKind::kCurved:
      return "curved";
    case PathKind::kRandomWalk:
      return "random_walk";
  }
  return "?";
}

PathKind parse_path(std::string_view name) {
  for (PathKind p : {PathKind::kStraight, PathKind::kCurved, PathKind::kRandomWalk})
    if (path_name(p) == name) return p;
  throw InputError("unknown path '" + std::string(name) + "' (expected straight, curved or random_walk)");
}

void validate_options(const ProceduralOptions& o) {
  if (!(o.fps >= kMinFps && o.fps <= kMaxFps))
    throw InputError("procedural motion: fps " + std::to_string(o.fps) + " is outside [1, 1000]");
  if (!(o.duration > 0 && o.duration <= 3600))
    throw InputError("procedural motion: duration " + std::to_string(o.duration) + " s is outside (0, 3600]");
  if (!(o.area_radius >= 0.5 && o.area_radius <= 1000))
    throw InputError("procedural motion: area_radius " + std::to_string(o.area_radius) +
                     " m is outside [0.5, 1000]");
  if (!(o.foot_joint_height >= 0.0 && o.foot_joint_height <= 0.3))
    throw InputError("procedural motion: foot_joint_height " + std::to_string(o.foot_joint_height) +
                     " m is outside [0, 0.3]");
  if (!(o.transition >= 0.05 && o.transition <= 2.0))
    throw InputError("procedural motion: transition " + std::to_string(o.transition) +
                     " s is outside [0.05, 2]");
}

ProceduralMotion procedural_motion(const ProceduralOptions& o, uint64_t seed, uint64_t index) {
  validate_options(o);
  const Stream root_stream(seed, index, "motion/procedural");
  Plan plan(o);
  plan.segments = plan_segments(o, root_stream.child("plan"));
  plan.frames = 1 + static_cast<int>(std::floor(o.duration * o.fps + 1e-9));
  plan.dt = 1.0 / o.fps;
  const LegGeometry geometry = leg_geometry(o.rest_joints, o);
  blend_controls(plan);
  integrate_path(plan, root_stream.child("path"));
  plan_footprints(plan);
  track_feet(plan);
  track_pelvis(plan, geometry);

  ProceduralMotion out;
  MotionClip& clip = out.clip;
  clip.name = "procedural_" + std::to_string(seed) + "_" + std::to_string(index);
  clip.fps = o.fps;
  pose_frames(plan, geometry, clip);
  validate_clip(clip, clip.name);
  out.segments = std::move(plan.segments);
  out.contact = std::move(plan.contact);
  return out;
}

}  // namespace bml::bodies
