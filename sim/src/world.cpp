#include "bml/sim/world.hpp"

#include <mujoco/mujoco.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <bml/bodies/frames.hpp>
#include <bml/scenes/mjcf_scene.hpp>
#include <bml/scenes/primitives.hpp>
#include <cmath>
#include <cstring>
#include <mutex>

#include "bml/core/error.hpp"
#include "skinned_actor.hpp"
#include "subject_tracker.hpp"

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
    mj_forward(model, data);  // body poses at t = 0, before the first step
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
             double subject_reflectivity, std::vector<PedestrianMotion> pedestrians, const SubjectDrive& drive)
    : layout_(layout),
      full_(std::make_unique<sensors::RayCaster>()) {
  if (motion.frames() < 1) throw InputError("world: the subject's motion has no frames");
  if (pedestrians.size() != layout_.pedestrians.size())
    throw InputError(fmt::format("world: {} pedestrian motions for {} pedestrians in the layout", pedestrians.size(),
                                 layout_.pedestrians.size()));
  subject_actor_ = std::make_unique<SkinnedActor>(
      std::move(body), layout.beta, scenes::on_terrain(motion, layout.terrain, layout.world_from_body),
      layout.world_from_body);
  scenes::MjcfSceneOptions mjcf;
  mjcf.timestep_s = 1.0 / physics_hz;
  if (drive.physics) mjcf.subject_body = &subject_actor_->body();
  physics_ = std::make_unique<Physics>(scenes::scene_mjcf(layout_, mjcf));
  if (drive.physics) {
    tracker_ = std::make_unique<SubjectTracker>(physics_->model, physics_->data, *subject_actor_, drive.tracking_hz,
                                                drive.root_tracking_hz);
    tracker_->reset(0.0);
  }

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

  // Pedestrians: deforming meshes in the full caster only, occluders of the subject.
  for (size_t k = 0; k < layout_.pedestrians.size(); ++k) {
    const auto& w = layout_.pedestrians[k];
    if (pedestrians[k].motion.frames() < 1) throw InputError("world: " + w.name + "'s motion has no frames");
    Walker walker;
    walker.actor = std::make_unique<SkinnedActor>(
        pedestrians[k].body, w.beta, scenes::on_terrain(pedestrians[k].motion, layout_.terrain, w.world_from_body),
        w.world_from_body);
    sensors::SurfaceLabels labels{sensors::SemanticClass::Pedestrian, instance++, static_cast<float>(w.reflectivity), {}, {}};
    walker.geometry = full_->add_deforming_mesh(
        body_mesh(walker.actor->body(), walker.actor->skinner().rest_vertices()), labels);
    const int id = mj_name2id(physics_->model, mjOBJ_BODY, (w.name + "_proxy").c_str());
    walker.mocap = id >= 0 ? physics_->model->body_mocapid[id] : -1;
    pedestrians_.push_back(std::move(walker));
  }

  // The subject: a deforming mesh with per-vertex body parts.
  const bodies::BodyModel& subject_body = subject_actor_->body();
  sensors::SurfaceLabels human{
      sensors::SemanticClass::Human, 0, static_cast<float>(subject_reflectivity), {}, {}};
  human.vertex_part.assign(subject_body.parts().begin(), subject_body.parts().end());
  // Per-part materials of the layout: one value for the whole surface when they agree.
  const auto& parts = layout_.part_reflectivity;
  if (parts.size() == static_cast<size_t>(bodies::kNumJoints)) {
    if (std::all_of(parts.begin(), parts.end(), [&](double r) { return r == parts.front(); })) {
      human.reflectivity = static_cast<float>(parts.front());
    } else {
      for (int part : subject_body.parts())
        human.vertex_reflectivity.push_back(static_cast<float>(parts.at(static_cast<size_t>(part))));
    }
  }
  const auto rest = body_mesh(subject_body, subject_actor_->skinner().rest_vertices());
  subject_in_full_ = full_->add_deforming_mesh(rest, human);
  vertices_.resize(rest.vertices.size());
  pose(0.0);
}

World::~World() = default;

bodies::Pose World::pose_at(double t) const {
  if (tracker_) return tracker_->pose_at(t);
  return subject_actor_->motion().pose(subject_actor_->nearest_frame(t));
}

Eigen::Vector3d World::trans_at(double t) const {
  if (tracker_) return tracker_->trans_at(t);
  return subject_actor_->motion().trans.row(subject_actor_->nearest_frame(t)).transpose();
}

bodies::Joints World::joints_world(double t) const {
  if (tracker_) return subject_actor_->joints_of(tracker_->pose_at(t), tracker_->trans_at(t));
  return subject_actor_->joints_world(t);
}

bodies::Joints World::target_joints_world(double t) const {
  return subject_actor_->joints_world(t);
}

bodies::Joints World::pedestrian_joints_world(size_t k, double t) const {
  return pedestrians_.at(k).actor->joints_world(t);
}

Eigen::AlignedBox3d World::subject_bounds(double t0, double t1) {
  // A tracking humanoid strays from its motion by less than this margin.
  constexpr double kTrackingMargin = 0.5;
  Eigen::AlignedBox3d box = subject_actor_->bounds(t0, t1);
  if (tracker_) {
    const Eigen::Vector3d margin = Eigen::Vector3d::Constant(kTrackingMargin);
    box = Eigen::AlignedBox3d(box.min() - margin, box.max() + margin);
  }
  return box;
}

void World::pose(double t) {
  pose(t, nullptr);
}

void World::pose(const sensors::Slice& slice) {
  pose(slice.t, &slice);
}

void World::pose(double t, const sensors::Slice* slice) {
  // The kinematic proxies follow the pelvis, standing on the ground; then physics runs to t.
  const double half = scenes::MjcfSceneOptions{}.subject_height_m / 2;
  const auto place_proxy = [&](int mocap, const Eigen::Vector3d& pelvis) {
    double* m = physics_->data->mocap_pos + 3 * mocap;
    m[0] = pelvis.x();
    m[1] = pelvis.y();
    m[2] = layout_.terrain.height(pelvis.x(), pelvis.y()) + half;
  };
  if (physics_->proxy_mocap >= 0) place_proxy(physics_->proxy_mocap, subject_actor_->pelvis_world(t));
  for (auto& w : pedestrians_)
    if (w.mocap >= 0) place_proxy(w.mocap, w.actor->pelvis_world(t));
  place_rigid(t);

  // Skinned people are skinned only for slices whose rays can reach them; a tracking humanoid in
  // its simulated state at t.
  const bool visible = !slice || slice->may_reach(subject_bounds(t, t));
  full_->set_enabled(subject_in_full_, visible);
  if (visible) {
    if (tracker_)
      subject_actor_->skin_pose(tracker_->pose_at(t), tracker_->trans_at(t), vertices_.data());
    else
      subject_actor_->skin(t, vertices_.data());
    full_->update_vertices(subject_in_full_, vertices_.data());
  }
  for (auto& w : pedestrians_) {
    const bool seen = !slice || slice->may_reach(w.actor->bounds(t, t));
    full_->set_enabled(w.geometry, seen);
    if (!seen) continue;
    w.vertices.resize(static_cast<size_t>(w.actor->skinner().rest_vertices().rows()) * 3);
    w.actor->skin(t, w.vertices.data());
    full_->update_vertices(w.geometry, w.vertices.data());
  }
}

void World::place_rigid(double t) {
  // Rigid poses: reuse those of an already simulated time, blend those around a time passed
  // already (another sensor's slices), else step physics to t.
  const std::vector<Eigen::Isometry3d>* poses = nullptr;
  for (const auto& [time, p] : pose_cache_)
    if (time == t) poses = &p;
  std::vector<Eigen::Isometry3d> blended;
  if (!poses && !pose_cache_.empty() && t < pose_cache_.back().first) {
    const auto& [before, after] = cached_around(t);
    const double w = after->first > before->first ? std::clamp((t - before->first) / (after->first - before->first), 0.0, 1.0) : 0.0;
    for (size_t k = 0; k < before->second.size(); ++k) {
      const Eigen::Isometry3d& a = before->second[k];
      const Eigen::Isometry3d& b = after->second[k];
      Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
      p.translate((1 - w) * a.translation() + w * b.translation());
      p.rotate(Eigen::Quaterniond(a.rotation()).slerp(w, Eigen::Quaterniond(b.rotation())));
      blended.push_back(p);
    }
    poses = &blended;
  }
  if (!poses) {
    while (physics_->data->time + 0.5 * physics_->model->opt.timestep < t) {
      move_kinematic(physics_->data->time);
      if (tracker_) tracker_->control();
      mj_step(physics_->model, physics_->data);
      if (tracker_) tracker_->record();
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

std::pair<World::CachedPoses, World::CachedPoses> World::cached_around(double t) const {
  // Cached times ascend; the first at or after t, and the one before it (or itself).
  auto after = std::lower_bound(pose_cache_.begin(), pose_cache_.end(), t,
                                [](const auto& entry, double time) { return entry.first < time; });
  if (after == pose_cache_.end()) --after;
  const auto before = after == pose_cache_.begin() ? after : std::prev(after);
  return {before, after};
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
