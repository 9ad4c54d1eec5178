#include "bml/bodies/mjcf_humanoid.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "bml/bodies/frames.hpp"
#include "bml/core/error.hpp"

namespace bml::bodies {
namespace {

using Eigen::Vector3d;

// Geometry of one part: capsule, box or sphere, in the world frame relative to its joint.
struct PartGeom {
  enum Kind { kCapsule, kBox, kSphere } kind = kCapsule;
  Vector3d from = Vector3d::Zero(), to = Vector3d::Zero();      // capsule axis
  Vector3d centre = Vector3d::Zero(), half = Vector3d::Zero();  // box/sphere
  double radius = 0;
};

int single_child(int k) {
  int child = -1, n = 0;
  for (int c = 0; c < kNumJoints; ++c)
    if (kParents[size_t(c)] == k) child = c, ++n;
  return n == 1 ? child : -1;
}

double segment_distance(const Vector3d& p, const Vector3d& a, const Vector3d& b) {
  const Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

std::string vec(const Vector3d& v) {
  return fmt::format("{:.5f} {:.5f} {:.5f}", v.x(), v.y(), v.z());
}

// The geom for part k from the vertices labelled k (body frame in, world frame out).
PartGeom part_geom(int k, const Vertices& v, const std::vector<int>& parts, const Joints& j) {
  std::vector<Vector3d> pts;
  for (Eigen::Index i = 0; i < v.rows(); ++i)
    if (parts[size_t(i)] == k) pts.push_back(v.row(i).transpose());
  const Vector3d jk = j.row(k).transpose();
  PartGeom g;
  if (pts.size() < 4) {
    g.kind = PartGeom::kSphere;
    g.radius = 0.02;
    return g;
  }
  Eigen::AlignedBox3d box;
  for (const auto& p : pts) box.extend(p);
  const bool torso_box = k == 0 || k == 3 || k == 6 || k == 9;
  const bool end_box = k == 7 || k == 8 || k == 10 || k == 11 || k == 20 || k == 21 || k == 22 || k == 23;
  if (torso_box || end_box) {
    // Boxes shrink a little: the part's bounding box overfills a rounded shape.
    const double fill = torso_box ? 0.85 : 0.9;
    g.kind = PartGeom::kBox;
    g.centre = body_to_world(box.center() - jk);
    g.half = (body_to_world(0.5 * fill * box.sizes())).cwiseAbs();
    return g;
  }
  if (k == 15) {
    g.kind = PartGeom::kSphere;
    g.centre = body_to_world(box.center() - jk);
    g.radius = 0.5 * box.sizes().minCoeff() * 0.95;
    return g;
  }
  // Capsule from the joint to its child (or the part's far end), radius the mean distance.
  const int c = single_child(k);
  Vector3d end = c >= 0 ? Vector3d(j.row(c).transpose()) : box.center();
  if (k == 13 || k == 14) end = j.row(k + 3).transpose();
  double r = 0;
  for (const auto& p : pts) r += segment_distance(p, jk, end);
  r = std::max(0.9 * r / double(pts.size()), 0.01);
  g.kind = PartGeom::kCapsule;
  const Vector3d axis = end - jk;
  const double len = axis.norm();
  const double inset = std::min(0.5 * r, 0.3 * len);
  g.from = body_to_world(axis.normalized() * inset);
  g.to = body_to_world(axis.normalized() * (len - inset));
  g.radius = r;
  return g;
}

// Names and attributes of the written tree: a prefix for every name, and what each joint and geom
// carries inline (empty when the model's <default> holds them).
struct TreeStyle {
  std::string prefix;
  std::string joint_attributes;
  std::string geom_attributes;
};

void write_body(std::string& out, int k, const Joints& j, const Vector3d& root_pos,
                const std::vector<PartGeom>& geoms, const MjcfOptions& opt, int depth, const TreeStyle& style) {
  const std::string pad(size_t(2 * depth + 4), ' ');
  const std::string name = style.prefix + std::string(kJointNames[size_t(k)]);
  const std::string& ja = style.joint_attributes;
  const std::string& ga = style.geom_attributes;
  const int p = kParents[size_t(k)];
  const Vector3d pos = p < 0 ? root_pos : body_to_world(j.row(k).transpose() - j.row(p).transpose());
  out += fmt::format("{}<body name=\"{}\" pos=\"{}\">\n", pad, name, vec(pos));
  if (p < 0) {
    out += fmt::format("{}  <freejoint name=\"{}root\"/>\n", pad, style.prefix);
  } else if (opt.ball_joints) {
    out += fmt::format("{}  <joint name=\"{}\" type=\"ball\"{}/>\n", pad, name, ja);
  } else {
    for (const char* axis : {"x", "y", "z"}) {
      const std::string dir = axis[0] == 'x' ? "1 0 0" : axis[0] == 'y' ? "0 1 0" : "0 0 1";
      out += fmt::format("{}  <joint name=\"{}_{}\" type=\"hinge\" axis=\"{}\"{}/>\n", pad, name, axis, dir, ja);
    }
  }
  const PartGeom& g = geoms[size_t(k)];
  switch (g.kind) {
    case PartGeom::kCapsule:
      out += fmt::format("{}  <geom name=\"{}\" type=\"capsule\" fromto=\"{} {}\" size=\"{:.5f}\"{}/>\n", pad,
                         name, vec(g.from), vec(g.to), g.radius, ga);
      break;
    case PartGeom::kBox:
      out += fmt::format("{}  <geom name=\"{}\" type=\"box\" pos=\"{}\" size=\"{}\"{}/>\n", pad, name,
                         vec(g.centre), vec(g.half), ga);
      break;
    case PartGeom::kSphere:
      out += fmt::format("{}  <geom name=\"{}\" type=\"sphere\" pos=\"{}\" size=\"{:.5f}\"{}/>\n", pad, name,
                         vec(g.centre), g.radius, ga);
      break;
  }
  for (int c = 0; c < kNumJoints; ++c)
    if (kParents[size_t(c)] == k) write_body(out, c, j, root_pos, geoms, opt, depth + 1, style);
  out += pad + "</body>\n";
}

}  // namespace

std::string mjcf_humanoid(const BodyModel& body, const Eigen::VectorXd& beta, const MjcfOptions& options) {
  if (!(options.density > 0) || !std::isfinite(options.density))
    throw InputError("mjcf humanoid: density must be a positive number, got " +
                     std::to_string(options.density));
  const Vertices v = body.rest_vertices(beta);
  const Joints j = regress_joints(body.lbs(), v);
  std::vector<PartGeom> geoms;
  for (int k = 0; k < kNumJoints; ++k) geoms.push_back(part_geom(k, v, body.parts(), j));

  // Root placement: the pelvis joint in the world, lifted onto the ground if asked.
  Vector3d root = body_to_world(j.row(0).transpose());
  if (options.stand_on_ground) root.z() -= v.col(1).minCoeff();

  std::string out;
  out += fmt::format("<mujoco model=\"{}\">\n", options.model_name);
  out += "  <compiler angle=\"radian\"/>\n";
  out += "  <option timestep=\"0.002\" gravity=\"0 0 -9.81\"/>\n";
  out += "  <default>\n";
  out += "    <joint damping=\"2\" armature=\"0.01\"/>\n";
  out += fmt::format("    <geom density=\"{:.3f}\" friction=\"1 0.005 0.0001\" rgba=\"0.8 0.6 0.5 1\"/>\n",
                     options.density);
  out += "  </default>\n";
  out += "  <worldbody>\n";
  if (options.with_floor) {
    out += "    <light pos=\"0 0 4\" dir=\"0 0 -1\"/>\n";
    out += "    <geom name=\"floor\" type=\"plane\" size=\"10 10 0.1\" rgba=\"0.7 0.7 0.7 1\"/>\n";
  }
  write_body(out, 0, j, root, geoms, options, 0, TreeStyle{});
  out += "  </worldbody>\n";
  out += "</mujoco>\n";
  return out;
}

std::string mjcf_humanoid_body(const BodyModel& body, const Eigen::VectorXd& beta, const std::string& prefix,
                               const Eigen::Vector3d& root_position, double density) {
  if (!(density > 0) || !std::isfinite(density))
    throw InputError("mjcf humanoid: density must be a positive number, got " + std::to_string(density));
  const Vertices v = body.rest_vertices(beta);
  const Joints j = regress_joints(body.lbs(), v);
  std::vector<PartGeom> geoms;
  for (int k = 0; k < kNumJoints; ++k) geoms.push_back(part_geom(k, v, body.parts(), j));
  TreeStyle style;
  style.prefix = prefix;
  style.joint_attributes = " damping=\"2\" armature=\"0.01\"";
  style.geom_attributes =
      fmt::format(" density=\"{:.3f}\" friction=\"1 0.005 0.0001\" contype=\"2\" conaffinity=\"1\"", density);
  std::string out;
  write_body(out, 0, j, root_position, geoms, MjcfOptions{}, 0, style);
  return out;
}

}  // namespace bml::bodies
