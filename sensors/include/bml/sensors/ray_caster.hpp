#pragma once
// Ray casting against triangle meshes, Embree 3 behind this interface.
//
// Static meshes are built once; rigid meshes are instances whose pose can change per time
// slice; deforming meshes take new vertex positions and are refitted. Call commit() after
// changes and before casting; changes and casts must not overlap.
#include <Eigen/Geometry>
#include <bml/core/error.hpp>
#include <bml/sensors/firing_schedule.hpp>
#include <bml/sensors/triangle_mesh.hpp>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace bml::sensors {

using GeometryId = int32_t;
constexpr GeometryId kNoGeometry = -1;

// One ray's nearest hit (distance = inf and geometry = kNoGeometry when it misses).
struct Hit {
  float distance = 0.0f;
  GeometryId geometry = kNoGeometry;
  uint32_t primitive = 0;
  float u = 0.0f, v = 0.0f;
  // Unit geometric normal in world frame, facing the ray.
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();
  bool hit() const { return geometry != kNoGeometry; }
};

// The labels of a hit, resolved from the geometry's SurfaceLabels.
struct HitLabels {
  SemanticClass semantic = SemanticClass::None;
  int32_t instance_id = -1;
  int16_t body_part = -1;
  // Vertex of the hit triangle with the largest barycentric weight (-1 when missing).
  int32_t nearest_vertex = -1;
  float reflectivity = 0.0f;
};

class RayCaster {
 public:
  struct Options {
    // Watertight intersection (RTC_SCENE_FLAG_ROBUST).
    bool robust = false;
    // 0 = all cores (TBB default).
    int threads = 0;
    // Use 16-wide coherent packets; false casts rays one by one.
    bool packets = true;
  };

  RayCaster();
  explicit RayCaster(const Options& options);
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  GeometryId add_static_mesh(const TriangleMesh& mesh, SurfaceLabels labels);
  // A rigid mesh placed by `world_from_mesh`, movable with set_pose().
  GeometryId add_rigid_mesh(const TriangleMesh& mesh, SurfaceLabels labels,
                            const Eigen::Isometry3d& world_from_mesh);
  // A mesh whose vertices change; topology is fixed.
  GeometryId add_deforming_mesh(const TriangleMesh& mesh, SurfaceLabels labels);

  void set_pose(GeometryId id, const Eigen::Isometry3d& world_from_mesh);
  // New positions (xyz per vertex, same count as at creation); refitted on commit().
  void update_vertices(GeometryId id, const float* xyz);
  // A disabled geometry is invisible to rays (and left out of bounds()) after the next commit().
  void set_enabled(GeometryId id, bool enabled);
  bool enabled(GeometryId id) const;
  void commit();
  // World bounds of the committed, enabled geometry (empty when there is none).
  Eigen::AlignedBox3d bounds() const;

  // Casts rays [begin, end) of `rays` (world frame) into hits[begin, end); hits is resized to
  // rays.size() when smaller. Parallel over packets of 16.
  void cast(const RayBatch& rays, std::vector<Hit>& hits, size_t begin = 0, size_t end = SIZE_MAX) const;
  // The same on the calling thread only; hits must already hold rays.size() entries.
  void cast_serial(const RayBatch& rays, std::vector<Hit>& hits, size_t begin, size_t end) const;
  // Casts every ray of `rays` as if geometry `only` were alone in the committed scene (the other
  // geometry is traversed but never hit; no commit of a second scene needed).
  void cast_only(GeometryId only, const RayBatch& rays, std::vector<Hit>& hits) const;
  // Runs fn(begin, end) over [0, n) in chunks of about `grain`, on the caster's threads.
  void parallel(size_t n, size_t grain, const std::function<void(size_t, size_t)>& fn) const;
  HitLabels labels(const Hit& hit) const;
  const SurfaceLabels& surface(GeometryId id) const;
  size_t geometry_count() const;
  size_t triangle_count() const;
  const Options& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bml::sensors
