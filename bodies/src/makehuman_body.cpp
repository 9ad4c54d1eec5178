// The CC0 MakeHuman hm08 base mesh with its CMU MotionBuilder rig, mapped onto
// SMPL's 24 joints and brought from MakeHuman's A-pose into SMPL's T-pose.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "bml/bodies/body_model.hpp"
#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "joint_regressor.hpp"

namespace bml::bodies {
namespace {

using Eigen::Vector3d;
using nlohmann::json;

// MakeHuman's OBJ is in decimetres; Y up and Z forward like SMPL.
constexpr double kObjToMetres = 0.1;

// Which SMPL joint each CMU bone's skin weight goes to (left side; the right mirrors).
const std::map<std::string, int>& bone_to_joint() {
  static const std::map<std::string, int> m = {{"Hips", 0},
                                               {"LHipJoint", 0},
                                               {"RHipJoint", 0},
                                               {"LowerBack", 3},
                                               {"Spine", 6},
                                               {"Spine1", 9},
                                               {"Neck", 12},
                                               {"Neck1", 12},
                                               {"Head", 15},
                                               {"LeftUpLeg", 1},
                                               {"LeftLeg", 4},
                                               {"LeftFoot", 7},
                                               {"LeftToeBase", 10},
                                               {"RightUpLeg", 2},
                                               {"RightLeg", 5},
                                               {"RightFoot", 8},
                                               {"RightToeBase", 11},
                                               {"LeftShoulder", 13},
                                               {"LeftArm", 16},
                                               {"LeftForeArm", 18},
                                               {"LeftHand", 20},
                                               {"LeftFingerBase", 22},
                                               {"LeftHandFinger1", 22},
                                               {"LThumb", 22},
                                               {"RightShoulder", 14},
                                               {"RightArm", 17},
                                               {"RightForeArm", 19},
                                               {"RightHand", 21},
                                               {"RightFingerBase", 23},
                                               {"RightHandFinger1", 23},
                                               {"RThumb", 23}};
  return m;
}

// Where each SMPL joint sits on the rig: a bone's head (or tail for the hands).
struct JointSource {
  const char* bone;
  bool tail;
};
constexpr std::array<JointSource, kNumJoints> kJointSources = {
    {{"Hips", false},      {"LeftUpLeg", false},    {"RightUpLeg", false},    {"LowerBack", false},
     {"LeftLeg", false},   {"RightLeg", false},     {"Spine", false},         {"LeftFoot", false},
     {"RightFoot", false}, {"Spine1", false},       {"LeftToeBase", false},   {"RightToeBase", false},
     {"Neck", false},      {"LeftShoulder", false}, {"RightShoulder", false}, {"Head", false},
     {"LeftArm", false},   {"RightArm", false},     {"LeftForeArm", false},   {"RightForeArm", false},
     {"LeftHand", false},  {"RightHand", false},    {"LeftFingerBase", true}, {"RightFingerBase", true}}};

json read_json(const std::filesystem::path& path) {
  try {
    return json::parse(read_file(path));
  } catch (const json::exception& e) {
    throw InputError(path.string() + ": not valid JSON: " + e.what());
  }
}

struct Obj {
  std::vector<Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;  // of group "body"
};

// Vertices and the triangulated faces of the "body" group of an OBJ file.
Obj read_body_obj(const std::filesystem::path& path) {
  const std::string text = read_file(path);
  std::istringstream in(text);
  Obj obj;
  std::string line, group;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto where = [&] { return path.string() + ":" + std::to_string(line_no) + ": "; };
    if (line.rfind("v ", 0) == 0) {
      std::istringstream ls(line.substr(2));
      Vector3d p;
      if (!(ls >> p.x() >> p.y() >> p.z()) || !p.allFinite()) throw InputError(where() + "bad vertex");
      obj.vertices.push_back(p * kObjToMetres);
    } else if (line.rfind("g ", 0) == 0) {
      group = line.substr(2);
    } else if (line.rfind("f ", 0) == 0 && group == "body") {
      std::istringstream ls(line.substr(2));
      std::vector<int> idx;
      for (std::string tok; ls >> tok;) {
        const long i = std::strtol(tok.c_str(), nullptr, 10);
        const long n = long(obj.vertices.size());
        const long v = i > 0 ? i - 1 : n + i;
        if (i == 0 || v < 0 || v >= n) throw InputError(where() + "face refers to a missing vertex");
        idx.push_back(int(v));
      }
      if (idx.size() < 3) throw InputError(where() + "face with fewer than 3 vertices");
      for (size_t k = 1; k + 1 < idx.size(); ++k) obj.triangles.push_back({idx[0], idx[k], idx[k + 1]});
    }
  }
  if (obj.triangles.empty()) throw InputError(path.string() + ": no faces in group 'body'");
  return obj;
}

// A rig position (Blender: Z up, -Y forward) in the SMPL body frame.
Vector3d rig_point(const json& p, const std::string& origin) {
  if (!p.is_array() || p.size() != 3) throw InputError(origin + ": default_position is not [x, y, z]");
  return {p[0].get<double>(), p[2].get<double>(), -p[1].get<double>()};
}

// Local rotations from MakeHuman's A-pose to SMPL's T-pose: arms horizontal
// along +-X, legs straight down with the slight outward tilt of the open body.
Pose a_to_t_pose(const Joints& rest) {
  Pose pose = Pose::Zero();
  struct Bone {
    int joint, child;
    Vector3d left_direction;  // mirrored in X for the right side
  };
  const Vector3d leg = Vector3d(0.038, -1, 0).normalized();
  const std::array<Bone, 10> chain = {{{1, 4, leg},
                                       {4, 7, leg},
                                       {2, 5, leg},
                                       {5, 8, leg},
                                       {16, 18, Vector3d::UnitX()},
                                       {18, 20, Vector3d::UnitX()},
                                       {20, 22, Vector3d::UnitX()},
                                       {17, 19, Vector3d::UnitX()},
                                       {19, 21, Vector3d::UnitX()},
                                       {21, 23, Vector3d::UnitX()}}};
  for (const Bone& b : chain) {
    const int k = b.joint;
    const auto g = forward_kinematics(rest, pose, Vector3d::Zero());
    const Vector3d now = (g[size_t(b.child)].translation() - g[size_t(k)].translation()).normalized();
    Vector3d want = b.left_direction;
    if (rest(k, 0) < 0) want.x() = -want.x();
    const Eigen::Matrix3d delta = Eigen::Quaterniond::FromTwoVectors(now, want).toRotationMatrix();
    const Eigen::Matrix3d parent = g[size_t(kParents[size_t(k)])].linear();
    const Eigen::Matrix3d local = axis_angle_to_matrix(pose.segment<3>(3 * k));
    pose.segment<3>(3 * k) = matrix_to_axis_angle(parent.transpose() * delta * parent * local);
  }
  return pose;
}

}  // namespace

std::shared_ptr<const BodyModel> load_makehuman(const std::filesystem::path& folder) {
  const auto obj_path = folder / "3dobjs" / "base.obj";
  const auto rig_path = folder / "rigs" / "standard" / "rig.cmu_mb.json";
  const auto weights_path = folder / "rigs" / "standard" / "weights.cmu_mb.json";
  const Obj obj = read_body_obj(obj_path);
  const json rig = read_json(rig_path);
  const json weights_doc = read_json(weights_path);

  // Keep the vertices the body's faces use, in their original order.
  std::vector<int> remap(obj.vertices.size(), -1);
  for (const auto& t : obj.triangles)
    for (int v : t) remap[size_t(v)] = 0;
  int nv = 0;
  for (auto& r : remap)
    if (r == 0) r = nv++;
  LbsModel m;
  m.v_template.resize(nv, 3);
  for (size_t i = 0; i < remap.size(); ++i)
    if (remap[i] >= 0) m.v_template.row(remap[i]) = obj.vertices[i].transpose();
  m.faces.resize(Eigen::Index(obj.triangles.size()), 3);
  for (size_t f = 0; f < obj.triangles.size(); ++f)
    for (int e = 0; e < 3; ++e) m.faces(Eigen::Index(f), e) = remap[size_t(obj.triangles[f][size_t(e)])];

  // Joints from the rig's bone heads and tails.
  Joints a_joints;
  for (int k = 0; k < kNumJoints; ++k) {
    const auto& src = kJointSources[size_t(k)];
    if (!rig.contains(src.bone)) throw InputError(rig_path.string() + ": missing bone '" + src.bone + "'");
    const json& end = rig[src.bone][src.tail ? "tail" : "head"];
    a_joints.row(k) = rig_point(end.at("default_position"), rig_path.string()).transpose();
  }

  // Bone weights summed per SMPL joint; the four largest kept and normalised.
  std::vector<std::array<double, kNumJoints>> w(static_cast<size_t>(nv));
  for (auto& row : w) row.fill(0.0);
  const json& bones = weights_doc.at("weights");
  for (const auto& [bone, joint] : bone_to_joint()) {
    if (!bones.contains(bone))
      throw InputError(weights_path.string() + ": no weights for bone '" + bone + "'");
    for (const auto& pair : bones[bone]) {
      const long v = pair.at(0).get<long>();
      const double x = pair.at(1).get<double>();
      if (v < 0 || size_t(v) >= remap.size() || !std::isfinite(x) || x < 0)
        throw InputError(weights_path.string() + ": bone '" + bone + "': bad entry [" + std::to_string(v) +
                         ", " + std::to_string(x) + "]");
      if (remap[size_t(v)] >= 0) w[size_t(remap[size_t(v)])][size_t(joint)] += x;
    }
  }
  std::vector<Eigen::Triplet<double>> trips;
  for (int i = 0; i < nv; ++i) {
    std::vector<std::pair<double, int>> c;
    for (int k = 0; k < kNumJoints; ++k)
      if (w[size_t(i)][size_t(k)] > 0) c.emplace_back(w[size_t(i)][size_t(k)], k);
    if (c.empty()) {
      // An unweighted vertex follows its nearest joint.
      int best = 0;
      for (int k = 1; k < kNumJoints; ++k)
        if ((a_joints.row(k) - m.v_template.row(i)).norm() <
            (a_joints.row(best) - m.v_template.row(i)).norm())
          best = k;
      c.emplace_back(1.0, best);
    }
    std::sort(c.begin(), c.end(), [](auto a, auto b) { return a.first > b.first; });
    if (c.size() > 4) c.resize(4);
    double sum = 0;
    for (auto& e : c) sum += e.first;
    for (auto& e : c) trips.emplace_back(i, e.second, e.first / sum);
  }
  m.weights = SparseRows(nv, kNumJoints);
  m.weights.setFromTriplets(trips.begin(), trips.end());

  // A-pose to T-pose by skinning, then the pelvis joint to the origin.
  const Pose to_t = a_to_t_pose(a_joints);
  const auto g = forward_kinematics(a_joints, to_t, Vector3d::Zero());
  Joints t_joints;
  for (int k = 0; k < kNumJoints; ++k) t_joints.row(k) = g[size_t(k)].translation().transpose();
  Vertices t_vertices(nv, 3);
  for (int i = 0; i < nv; ++i) {
    Vector3d p = Vector3d::Zero();
    for (SparseRows::InnerIterator it(m.weights, i); it; ++it) {
      const int k = int(it.col());
      p += it.value() * (g[size_t(k)].linear() * (m.v_template.row(i) - a_joints.row(k)).transpose() +
                         g[size_t(k)].translation());
    }
    t_vertices.row(i) = p.transpose();
  }
  const Eigen::RowVector3d origin = t_joints.row(0);
  m.v_template = t_vertices.rowwise() - origin;
  t_joints = t_joints.rowwise() - origin;

  m.parts = detail::dominant_parts(m.weights);
  m.joint_regressor = detail::ring_joint_regressor(m.v_template, m.parts, t_joints);
  m.shapedirs.resize(3 * nv, 0);
  return std::make_shared<BodyModel>("makehuman:" + folder.string(), std::move(m));
}

}  // namespace bml::bodies
