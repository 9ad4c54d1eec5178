#include "bml/sim/world.hpp"

#include <mujoco/mujoco.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <bml/bodies/frames.hpp>
#include <bml/scenes/mjcf_scene.hpp>
#include <bml/scenes/primitives.hpp>
#include <cmath>
#include <cstring>
#include <mutex>

#include "bml/core/error.hpp"

namespace bml::sim {

namespace {

// MuJoCo's warnings go to the log, not to MUJOCO_LOG.TXT in the working directory.
void log_mujoco_warning(const char* message) {
  spdlog::warn("mujoco: {}", message);
}

}  // namespace

// MuJoCo model and data, loaded from the layout's MJCF through a virtual file system.
struct World::Physics {
  mjModel* model = nullptr;
  mjData* data = nullptr;
  int proxy_mocap = -1;
  std::vector<int> occluder_body;  // MuJoCo body id per dynamic layout box
  std::vector<int> kinematic_mocap;  // MuJoCo mocap id per kinematic layout occluder

  explicit Physics(const scenes::MjcfScene& scene) {
    static std::once_flag hook;
    std::call_once(hook, [] { mju_user_warning = log_mujoco_warning; });
    auto vfs = std::make_unique<mjVFS>();
    mj_defaultVFS(vfs.get());
    // The XML and the files it names, in memory.
    auto add = [&](const std::string& name, const std::string& bytes) {
      if (mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(bytes.size())) != 0)
        throw RuntimeError("mujoco: cannot create VFS file " + name);
      std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), name.c_str())], bytes.data(), bytes.size());
    };
    add("scene.xml", scene.xml);
    for (const auto& [name, bytes] : scene.files) add(name, bytes);
    char error[1024] = {0};
    model = mj_loadXML("scene.xml", vfs.get(), error, sizeof error);
    mj_deleteVFS(vfs.get());
    if (!model) throw RuntimeError(std::string("mujoco: generated scene rejected: ") + error);
    data = mj_makeData(model);
    const int proxy = mj_name2id(model, mjOBJ_BODY, "subject_proxy");
    proxy_mocap = proxy >= 0 ? model->body_mocapid[proxy] : -1;
  }
  ~Physics() {
    if (data) mj_deleteData(data);
    if (model) mj_deleteModel(model);
  }
};

namespace {

sensors::TriangleMesh body_mesh(const bodies::BodyModel& body, const bodies::Vertices& v) {
  sensors::TriangleMesh m;
  m.vertices.resize(static_cast<size_t>(v.rows()) * 3);
  for (Eigen::Index i = 0; i < v.rows(); ++i)
    for (int d = 0; d < 3; ++d) m.vertices[3 * i + d] = static_cast<float>(v(i, d));
  const auto& f = body.faces();
  m.triangles.resize(static_cast<size_t>(f.rows()) * 3);
  for (Eigen::Index i = 0; i < f.rows(); ++i)
    for (int d = 0; d < 3; ++d) m.triangles[3 * i + d] = static_cast<uint32_t>(f(i, d));
  return m;
}

}  // namespace

World::World(const scenes::Layout& layout, std::shared_ptr<const bodies::BodyModel> body,
             bodies::MotionClip motion, double physics_hz, double ground_reflectivity,
             double subject_reflectivity)
    : layout_(layout),
      body_(std::move(body)),
      motion_(scenes::on_terrain(motion, layout.terrain, layout.world_from_body)),
      skinner_(body_->skinner(layout.beta)),
      full_(std::make_unique<sensors::RayCaster>()),
      subject_(std::make_unique<sensors::RayCaster>()) {
  if (motion_.frames() < 1) throw InputError("world: the subject's motion has no frames");
  scenes::MjcfSceneOptions mjcf;
  mjcf.timestep_s = 1.0 / physics_hz;
  physics_ = std::make_unique<Physics>(scenes::scene_mjcf(layout_, mjcf));

  // Ground and occluders: static meshes, or rigid instances for physics-driven occluders.
  sensors::SurfaceLabels ground{
      sensors::SemanticClass::Ground, -1, static_cast<float>(ground_reflectivity), {}, {}};
  full_->add_static_mesh(layout_.terrain.mesh(), ground);
  int instance = 1;
  for (size_t i = 0; i < layout_.occluders.size(); ++i) {
    const auto& b = layout_.occluders[i];
    sensors::SurfaceLabels labels{
        b.dynamic ? sensors::SemanticClass::DynamicOccluder : sensors::SemanticClass::StaticOccluder,
        instance++,
        static_cast<float>(b.reflectivity),
        {},
        {}};
    const auto mesh = scenes::occluder_mesh(b);
    if (b.kinematic()) {
      labels.semantic = sensors::SemanticClass::DynamicOccluder;
      kinematic_occluders_.emplace_back(i, full_->add_rigid_mesh(mesh, labels, b.world_from_base));
      const int id = mj_name2id(physics_->model, mjOBJ_BODY, b.name.c_str());
      physics_->kinematic_mocap.push_back(id >= 0 ? physics_->model->body_mocapid[id] : -1);
      if (b.scheduled()) scheduled_occluders_.emplace_back(i, kinematic_occluders_.back().second);
    } else if (b.scheduled()) {
      // An instance of its own, switched on and off without rebuilding the static scene.
      scheduled_occluders_.emplace_back(i, full_->add_rigid_mesh(mesh, labels, b.world_from_base));
    } else if (!b.dynamic) {
      sensors::TriangleMesh placed = mesh;
      for (size_t k = 0; k < placed.vertex_count(); ++k) {
        const Eigen::Vector3d p =
            b.world_from_base *
            Eigen::Vector3d(placed.vertices[3 * k], placed.vertices[3 * k + 1], placed.vertices[3 * k + 2]);
        for (int d = 0; d < 3; ++d) placed.vertices[3 * k + d] = static_cast<float>(p[d]);
      }
      full_->add_static_mesh(placed, labels);
    } else {
      dynamic_occluders_.emplace_back(i, full_->add_rigid_mesh(mesh, labels, b.world_from_base));
      physics_->occluder_body.push_back(mj_name2id(physics_->model, mjOBJ_BODY, b.name.c_str()));
    }
  }

  // The subject: a deforming mesh with per-vertex body parts, in both casters.
  sensors::SurfaceLabels human{
      sensors::SemanticClass::Human, 0, static_cast<float>(subject_reflectivity), {}, {}};
  human.vertex_part.assign(body_->parts().begin(), body_->parts().end());
  // Per-part materials of the layout: one value for the whole surface when they agree.
  const auto& parts = layout_.part_reflectivity;
  if (parts.size() == static_cast<size_t>(bodies::kNumJoints)) {
    if (std::all_of(parts.begin(), parts.end(), [&](double r) { return r == parts.front(); })) {
      human.reflectivity = static_cast<float>(parts.front());
    } else {
      for (int part : body_->parts())
        human.vertex_reflectivity.push_back(static_cast<float>(parts.at(static_cast<size_t>(part))));
    }
  }
  const auto rest = body_mesh(*body_, skinner_.rest_vertices());
  subject_in_full_ = full_->add_deforming_mesh(rest, human);
  subject_alone_ = subject_->add_deforming_mesh(rest, human);
  vertices_.resize(rest.vertices.size());
  pose(0.0);
}

World::~World() = default;

bodies::Pose World::pose_at(double t) const {
  const int f = std::clamp(static_cast<int>(std::lround(t * motion_.fps)), 0, motion_.frames() - 1);
  return motion_.pose(f);
}

Eigen::Vector3d World::trans_at(double t) const {
  const int f = std::clamp(static_cast<int>(std::lround(t * motion_.fps)), 0, motion_.frames() - 1);
  return motion_.trans.row(f).transpose();
}

bodies::Joints World::joints_world(double t) const {
  // FK of the same motion frame as pose_at(t), so that poses and joints agree exactly.
  const int f = std::clamp(static_cast<int>(std::lround(t * motion_.fps)), 0, motion_.frames() - 1);
  const bodies::Joints j = skinner_.pose(motion_.pose(f), motion_.trans.row(f).transpose()).joints;
  bodies::Joints out;
  for (int k = 0; k < bodies::kNumJoints; ++k)
    out.row(k) = (layout_.world_from_body * j.row(k).transpose()).transpose();
  return out;
}

const World::Posed& World::posed(int frame) {
  // Slices of one sweep (and the sweeps of one frame) reuse a handful of motion frames.
  for (const auto& p : posed_cache_)
    if (p.frame == frame) return p;
  Posed p{frame, skinner_.pose(motion_.pose(frame), motion_.trans.row(frame).transpose()), {}};
  for (Eigen::Index i = 0; i < p.body.vertices.rows(); ++i) p.box.extend(p.body.vertices.row(i).transpose());
  posed_cache_.push_back(std::move(p));
  return posed_cache_.back();
}

Eigen::AlignedBox3d World::subject_bounds(double t0, double t1) {
  while (posed_cache_.size() > 14) posed_cache_.pop_front();
  const double last = static_cast<double>(motion_.frames() - 1);
  const int f0 = static_cast<int>(std::floor(std::clamp(t0 * motion_.fps, 0.0, last)));
  const int f1 = static_cast<int>(std::ceil(std::clamp(t1 * motion_.fps, 0.0, last)));
  // Blended vertices stay inside the union of the boxes of the frames around them.
  Eigen::AlignedBox3d body;
  for (int f = f0; f <= f1; ++f) body.extend(posed(f).box);
  Eigen::AlignedBox3d world;
  for (int k = 0; k < 8; ++k) {
    world.extend(layout_.world_from_body * body.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)));
  }
  return world;
}

void World::skin(double t) {
  // Evict here, never inside posed(): the two references below must stay valid.
  while (posed_cache_.size() > 14) posed_cache_.pop_front();
  const double x = std::clamp(t * motion_.fps, 0.0, static_cast<double>(motion_.frames() - 1));
  const int f0 = static_cast<int>(std::floor(x)), f1 = std::min(f0 + 1, motion_.frames() - 1);
  const double w = x - f0;
  const bodies::PosedBody& a = posed(f0).body;
  const bodies::PosedBody& b = posed(f1).body;
  const Eigen::Matrix3d R = layout_.world_from_body.linear();
  const Eigen::Vector3d T = layout_.world_from_body.translation();
  for (Eigen::Index i = 0; i < a.vertices.rows(); ++i) {
    const Eigen::Vector3d p = (1.0 - w) * a.vertices.row(i).transpose() + w * b.vertices.row(i).transpose();
    const Eigen::Vector3d q = R * p + T;
    for (int d = 0; d < 3; ++d) vertices_[3 * i + d] = static_cast<float>(q[d]);
  }
  full_->update_vertices(subject_in_full_, vertices_.data());
  subject_->update_vertices(subject_alone_, vertices_.data());
}

void World::pose(double t) {
  pose(t, nullptr);
}

void World::pose(const sensors::Slice& slice) {
  pose(slice.t, &slice);
}

void World::pose(double t, const sensors::Slice* slice) {
  const bool visible = !slice || slice->may_reach(subject_bounds(t, t));
  full_->set_enabled(subject_in_full_, visible);
  subject_->set_enabled(subject_alone_, visible);
  if (visible) skin(t);
  // The kinematic proxy follows the pelvis.
  if (physics_->proxy_mocap >= 0) {
    const int f = std::clamp(static_cast<int>(std::floor(t * motion_.fps)), 0, motion_.frames() - 1);
    const Eigen::Vector3d pelvis = layout_.world_from_body * posed(f).body.joints.row(0).transpose();
    double* m = physics_->data->mocap_pos + 3 * physics_->proxy_mocap;
    m[0] = pelvis.x();
    m[1] = pelvis.y();
    m[2] = layout_.terrain.height(pelvis.x(), pelvis.y()) + scenes::MjcfSceneOptions{}.subject_height_m / 2;
  }
  place_rigid(t);
}

void World::place_rigid(double t) {
  // Rigid poses: reuse those of an already simulated time, else step physics to t.
  const std::vector<Eigen::Isometry3d>* poses = nullptr;
  for (const auto& [time, p] : pose_cache_)
    if (time == t) poses = &p;
  if (!poses) {
    while (physics_->data->time + 0.5 * physics_->model->opt.timestep < t) {
      move_kinematic(physics_->data->time);
      mj_step(physics_->model, physics_->data);
    }
    std::vector<Eigen::Isometry3d> p;
    for (size_t k = 0; k < dynamic_occluders_.size(); ++k) {
      const int id = physics_->occluder_body[k];
      const auto& box = layout_.occluders[dynamic_occluders_[k].first];
      Eigen::Isometry3d body = Eigen::Isometry3d::Identity();
      const double* x = physics_->data->xpos + 3 * id;
      const double* q = physics_->data->xquat + 4 * id;
      body.translate(Eigen::Vector3d(x[0], x[1], x[2]));
      body.rotate(Eigen::Quaterniond(q[0], q[1], q[2], q[3]));
      // MuJoCo's box bodies sit at the box centre, mesh bodies at the base (the mesh origin).
      p.push_back(box.mesh ? body : body * Eigen::Translation3d(0, 0, -box.size.z() / 2));
    }
    if (pose_cache_.size() > 512) pose_cache_.erase(pose_cache_.begin(), pose_cache_.begin() + 256);
    pose_cache_.emplace_back(t, std::move(p));
    poses = &pose_cache_.back().second;
  }
  for (size_t k = 0; k < dynamic_occluders_.size(); ++k) full_->set_pose(dynamic_occluders_[k].second, (*poses)[k]);
  for (const auto& [index, geometry] : kinematic_occluders_)
    full_->set_pose(geometry, layout_.occluders[index].pose_at(t, layout_.terrain));
  for (const auto& [index, geometry] : scheduled_occluders_)
    full_->set_enabled(geometry, layout_.occluders[index].present_at(t));
}

void World::move_kinematic(double t) {
  // MuJoCo's mocap bodies sit where the MJCF put them: box centre, or a mesh's base.
  for (size_t k = 0; k < kinematic_occluders_.size(); ++k) {
    const int m = physics_->kinematic_mocap[k];
    if (m < 0) continue;
    const auto& b = layout_.occluders[kinematic_occluders_[k].first];
    const Eigen::Isometry3d base = b.pose_at(t, layout_.terrain);
    const Eigen::Vector3d c = b.mesh ? base.translation() : Eigen::Vector3d(base * Eigen::Vector3d(0, 0, b.size.z() / 2));
    const Eigen::Quaterniond q(base.rotation());
    double* pos = physics_->data->mocap_pos + 3 * m;
    double* quat = physics_->data->mocap_quat + 4 * m;
    for (int d = 0; d < 3; ++d) pos[d] = c[d];
    quat[0] = q.w(), quat[1] = q.x(), quat[2] = q.y(), quat[3] = q.z();
  }
}

}  // namespace bml::sim
