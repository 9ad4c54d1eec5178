// Embree 3 backend of RayCaster: a two-level scene (LOW top level so deforming meshes can be
// refitted), rigid meshes as instances, 16-wide coherent packets spread over oneTBB.
#include "bml/sensors/ray_caster.hpp"

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <xmmintrin.h>

#include <bml/core/error.hpp>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

namespace bml::sensors {

namespace {

void on_embree_error(void* user, RTCError code, const char* what) {
  auto* last = static_cast<std::string*>(user);
  *last = "embree error " + std::to_string(static_cast<int>(code)) + ": " + (what ? what : "");
}

// An intersection context that keeps only the hits on one top-level geometry.
struct OnlyContext {
  RTCIntersectContext base;
  unsigned only = RTC_INVALID_GEOMETRY_ID;
};

void keep_only(const RTCFilterFunctionNArguments* args) {
  const auto* ctx = reinterpret_cast<const OnlyContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (!args->valid[i]) continue;
    const unsigned inst = RTCHitN_instID(args->hit, args->N, i, 0);
    const unsigned id = inst != RTC_INVALID_GEOMETRY_ID ? inst : RTCHitN_geomID(args->hit, args->N, i);
    if (id != ctx->only) args->valid[i] = 0;
  }
}

enum class Kind { Static, Rigid, Deforming };

struct Entry {
  explicit Entry(Kind k) : kind(k) {}
  Kind kind;
  RTCGeometry geometry = nullptr;   // in the top scene (mesh or instance)
  RTCScene instanced = nullptr;     // rigid meshes only
  RTCGeometry mesh = nullptr;       // the triangle geometry itself
  std::vector<float> vertices;      // deforming: shared, padded by one float
  std::vector<uint32_t> triangles;  // for nearest-vertex labels
  size_t vertex_count = 0;
  Eigen::Matrix3f rotation = Eigen::Matrix3f::Identity();
  Eigen::Matrix<float, 3, 4> transform = Eigen::Matrix<float, 3, 4>::Zero();  // rigid: as Embree has it
  SurfaceLabels labels;
  bool enabled = true;
};

}  // namespace

struct RayCaster::Impl {
  Options options;
  std::string last_error;
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<Entry> entries;
  tbb::task_arena arena;

  explicit Impl(const Options& o)
      : options(o), arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic) {
    device = rtcNewDevice("start_threads=0,set_affinity=0");
    if (!device) throw RuntimeError("ray caster: cannot create the Embree device");
    rtcSetDeviceErrorFunction(device, on_embree_error, &last_error);
    scene = rtcNewScene(device);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_LOW);
    auto flags = static_cast<RTCSceneFlags>(RTC_SCENE_FLAG_DYNAMIC | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
    if (o.robust) flags = static_cast<RTCSceneFlags>(flags | RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneFlags(scene, flags);
  }

  ~Impl() {
    for (auto& e : entries) {
      if (e.geometry) rtcReleaseGeometry(e.geometry);
      if (e.instanced) rtcReleaseScene(e.instanced);
    }
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  void check(const char* doing) {
    if (!last_error.empty()) {
      std::string msg = std::string("ray caster: ") + doing + ": " + last_error;
      last_error.clear();
      throw RuntimeError(msg);
    }
  }

  static void check_mesh(const TriangleMesh& mesh, const SurfaceLabels& labels) {
    const size_t nv = mesh.vertex_count();
    if ((!labels.vertex_part.empty() && labels.vertex_part.size() != nv) ||
        (!labels.vertex_reflectivity.empty() && labels.vertex_reflectivity.size() != nv)) {
      throw InputError("ray caster: per-vertex labels must have one entry per vertex");
    }
    if (mesh.vertices.size() % 3 != 0 || mesh.triangles.size() % 3 != 0) {
      throw InputError("ray caster: mesh arrays must hold xyz triples and index triples");
    }
    if (mesh.triangles.empty()) throw InputError("ray caster: mesh has no triangles");
    for (uint32_t i : mesh.triangles) {
      if (i >= mesh.vertex_count()) throw InputError("ray caster: triangle index out of range");
    }
  }

  // A triangle geometry over `vertices` (copied unless a shared buffer is given).
  RTCGeometry make_mesh(const TriangleMesh& mesh, RTCBuildQuality quality, float* shared) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    const size_t nv = mesh.vertex_count(), nt = mesh.triangle_count();
    if (shared) {
      rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, shared, 0,
                                 3 * sizeof(float), nv);
    } else {
      auto* v = static_cast<float*>(
          rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
      std::copy(mesh.vertices.begin(), mesh.vertices.end(), v);
    }
    auto* idx = static_cast<uint32_t*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), nt));
    std::copy(mesh.triangles.begin(), mesh.triangles.end(), idx);
    rtcSetGeometryBuildQuality(g, quality);
    rtcCommitGeometry(g);
    return g;
  }

  GeometryId attach(Entry e) {
    const auto id = static_cast<GeometryId>(entries.size());
    rtcAttachGeometryByID(scene, e.geometry, static_cast<unsigned>(id));
    entries.push_back(std::move(e));
    check("adding a geometry");
    return id;
  }

  Entry& entry(GeometryId id, Kind kind, const char* what) {
    if (id < 0 || static_cast<size_t>(id) >= entries.size() || entries[id].kind != kind) {
      throw InputError(std::string("ray caster: geometry ") + std::to_string(id) + " is not " + what);
    }
    return entries[id];
  }

  // Places a rigid mesh; false (and nothing for Embree to rebuild) when it is already there.
  static bool set_transform(Entry& e, const Eigen::Isometry3d& pose) {
    const Eigen::Matrix<float, 3, 4> m = pose.matrix().topRows<3>().cast<float>();
    if (m == e.transform) return false;
    e.transform = m;
    e.rotation = m.leftCols<3>();
    rtcSetGeometryTransform(e.geometry, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, e.transform.data());
    return true;
  }

  void finish_hit(float dx, float dy, float dz, float tfar, float ngx, float ngy, float ngz, unsigned geom,
                  unsigned inst, unsigned prim, float u, float v, Hit& h) const {
    if (geom == RTC_INVALID_GEOMETRY_ID) {
      h = Hit{};
      h.distance = std::numeric_limits<float>::infinity();
      return;
    }
    const unsigned id = inst != RTC_INVALID_GEOMETRY_ID ? inst : geom;
    const Entry& e = entries[id];
    Eigen::Vector3f n(ngx, ngy, ngz);
    if (e.kind == Kind::Rigid) n = e.rotation * n;
    // Unit length, facing the ray.
    const float sign = n.x() * dx + n.y() * dy + n.z() * dz > 0.0f ? -1.0f : 1.0f;
    n *= sign / std::sqrt(n.squaredNorm());
    h.distance = tfar;
    h.geometry = static_cast<GeometryId>(id);
    h.primitive = prim;
    h.u = u;
    h.v = v;
    h.normal = n;
  }

  // Casts [b, e) one packet of 16 at a time (or ray by ray), seeing geometry `only` alone when set.
  void cast_block(const RayBatch& r, std::vector<Hit>& hits, size_t b, size_t e,
                  GeometryId only = kNoGeometry) const {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    OnlyContext only_ctx;
    RTCIntersectContext& ctx = only_ctx.base;
    rtcInitIntersectContext(&ctx);
    if (only != kNoGeometry) {
      only_ctx.only = static_cast<unsigned>(only);
      ctx.filter = keep_only;
    }
    const float tfar = std::numeric_limits<float>::infinity();
    if (!options.packets) {
      ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
      for (size_t i = b; i < e; ++i) {
        RTCRayHit rh;
        rh.ray.org_x = r.ox[i];
        rh.ray.org_y = r.oy[i];
        rh.ray.org_z = r.oz[i];
        rh.ray.dir_x = r.dx[i];
        rh.ray.dir_y = r.dy[i];
        rh.ray.dir_z = r.dz[i];
        rh.ray.tnear = 0.0f;
        rh.ray.tfar = tfar;
        rh.ray.time = 0.0f;
        rh.ray.mask = ~0u;
        rh.ray.id = 0;
        rh.ray.flags = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene, &ctx, &rh);
        finish_hit(rh.ray.dir_x, rh.ray.dir_y, rh.ray.dir_z, rh.ray.tfar, rh.hit.Ng_x, rh.hit.Ng_y,
                   rh.hit.Ng_z, rh.hit.geomID, rh.hit.instID[0], rh.hit.primID, rh.hit.u, rh.hit.v, hits[i]);
      }
      return;
    }
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(64) RTCRayHit16 p;
    alignas(64) int valid[16];
    // Fields Embree never writes are set once; full packets copy 16 lanes at a time.
    for (size_t k = 0; k < 16; ++k) {
      p.ray.tnear[k] = 0.0f;
      p.ray.time[k] = 0.0f;
      p.ray.mask[k] = ~0u;
      p.ray.id[k] = static_cast<unsigned>(k);
      p.ray.flags[k] = 0;
    }
    for (size_t s = b; s < e; s += 16) {
      const size_t n = std::min<size_t>(16, e - s);
      if (n == 16) {
        std::memcpy(p.ray.org_x, &r.ox[s], sizeof p.ray.org_x);
        std::memcpy(p.ray.org_y, &r.oy[s], sizeof p.ray.org_y);
        std::memcpy(p.ray.org_z, &r.oz[s], sizeof p.ray.org_z);
        std::memcpy(p.ray.dir_x, &r.dx[s], sizeof p.ray.dir_x);
        std::memcpy(p.ray.dir_y, &r.dy[s], sizeof p.ray.dir_y);
        std::memcpy(p.ray.dir_z, &r.dz[s], sizeof p.ray.dir_z);
      } else {
        for (size_t k = 0; k < 16; ++k) {
          const size_t i = s + std::min(k, n - 1);
          p.ray.org_x[k] = r.ox[i];
          p.ray.org_y[k] = r.oy[i];
          p.ray.org_z[k] = r.oz[i];
          p.ray.dir_x[k] = r.dx[i];
          p.ray.dir_y[k] = r.dy[i];
          p.ray.dir_z[k] = r.dz[i];
        }
      }
      for (size_t k = 0; k < 16; ++k) {
        valid[k] = k < n ? -1 : 0;
        p.ray.tfar[k] = tfar;
        p.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        p.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, scene, &ctx, &p);
      for (size_t k = 0; k < n; ++k) {
        finish_hit(p.ray.dir_x[k], p.ray.dir_y[k], p.ray.dir_z[k], p.ray.tfar[k], p.hit.Ng_x[k],
                   p.hit.Ng_y[k], p.hit.Ng_z[k], p.hit.geomID[k], p.hit.instID[0][k], p.hit.primID[k],
                   p.hit.u[k], p.hit.v[k], hits[s + k]);
      }
    }
  }
};

RayCaster::RayCaster() : RayCaster(Options{}) {}
RayCaster::RayCaster(const Options& options) : impl_(std::make_unique<Impl>(options)) {}
RayCaster::~RayCaster() = default;

GeometryId RayCaster::add_static_mesh(const TriangleMesh& mesh, SurfaceLabels labels) {
  Impl::check_mesh(mesh, labels);
  Entry e(Kind::Static);
  e.mesh = e.geometry = impl_->make_mesh(mesh, RTC_BUILD_QUALITY_HIGH, nullptr);
  e.triangles = mesh.triangles;
  e.vertex_count = mesh.vertex_count();
  e.labels = std::move(labels);
  return impl_->attach(std::move(e));
}

GeometryId RayCaster::add_rigid_mesh(const TriangleMesh& mesh, SurfaceLabels labels,
                                     const Eigen::Isometry3d& world_from_mesh) {
  Impl::check_mesh(mesh, labels);
  Entry e(Kind::Rigid);
  e.instanced = rtcNewScene(impl_->device);
  rtcSetSceneFlags(e.instanced, RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);  // cast_only reaches inside
  e.mesh = impl_->make_mesh(mesh, RTC_BUILD_QUALITY_HIGH, nullptr);
  rtcAttachGeometry(e.instanced, e.mesh);
  rtcReleaseGeometry(e.mesh);
  rtcCommitScene(e.instanced);
  e.geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_INSTANCE);
  rtcSetGeometryInstancedScene(e.geometry, e.instanced);
  Impl::set_transform(e, world_from_mesh);
  rtcCommitGeometry(e.geometry);
  e.triangles = mesh.triangles;
  e.vertex_count = mesh.vertex_count();
  e.labels = std::move(labels);
  return impl_->attach(std::move(e));
}

GeometryId RayCaster::add_deforming_mesh(const TriangleMesh& mesh, SurfaceLabels labels) {
  Impl::check_mesh(mesh, labels);
  Entry e(Kind::Deforming);
  e.vertices = mesh.vertices;
  e.vertices.push_back(0.0f);  // Embree reads the last vertex with a 16-byte load
  e.mesh = e.geometry = impl_->make_mesh(mesh, RTC_BUILD_QUALITY_REFIT, e.vertices.data());
  e.triangles = mesh.triangles;
  e.vertex_count = mesh.vertex_count();
  e.labels = std::move(labels);
  return impl_->attach(std::move(e));
}

void RayCaster::set_pose(GeometryId id, const Eigen::Isometry3d& world_from_mesh) {
  Entry& e = impl_->entry(id, Kind::Rigid, "a rigid mesh");
  if (Impl::set_transform(e, world_from_mesh)) rtcCommitGeometry(e.geometry);
}

void RayCaster::update_vertices(GeometryId id, const float* xyz) {
  Entry& e = impl_->entry(id, Kind::Deforming, "a deforming mesh");
  std::copy(xyz, xyz + 3 * e.vertex_count, e.vertices.begin());
  rtcUpdateGeometryBuffer(e.geometry, RTC_BUFFER_TYPE_VERTEX, 0);
  rtcCommitGeometry(e.geometry);
}

void RayCaster::set_enabled(GeometryId id, bool enabled) {
  if (id < 0 || static_cast<size_t>(id) >= impl_->entries.size())
    throw InputError("ray caster: no geometry " + std::to_string(id));
  Entry& e = impl_->entries[id];
  if (e.enabled == enabled) return;
  e.enabled = enabled;
  if (enabled) {
    rtcEnableGeometry(e.geometry);
  } else {
    rtcDisableGeometry(e.geometry);
  }
}

bool RayCaster::enabled(GeometryId id) const {
  return impl_->entries.at(id).enabled;
}

Eigen::AlignedBox3d RayCaster::bounds() const {
  Eigen::AlignedBox3d box;
  bool any = false;
  for (const auto& e : impl_->entries) any = any || e.enabled;
  if (!any) return box;
  alignas(16) RTCBounds b;
  rtcGetSceneBounds(impl_->scene, &b);
  if (!(b.lower_x <= b.upper_x)) return box;
  box.extend(Eigen::Vector3d(b.lower_x, b.lower_y, b.lower_z));
  box.extend(Eigen::Vector3d(b.upper_x, b.upper_y, b.upper_z));
  return box;
}

void RayCaster::commit() {
  impl_->arena.execute([&] { rtcCommitScene(impl_->scene); });
  impl_->check("committing the scene");
}

void RayCaster::cast(const RayBatch& rays, std::vector<Hit>& hits, size_t begin, size_t end) const {
  end = std::min(end, rays.size());
  if (hits.size() < rays.size()) hits.resize(rays.size());
  if (begin >= end) return;
  constexpr size_t kGrain = 16 * 32;
  const size_t blocks = (end - begin + kGrain - 1) / kGrain;
  impl_->arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t k = r.begin(); k != r.end(); ++k) {
        const size_t b = begin + k * kGrain;
        impl_->cast_block(rays, hits, b, std::min(end, b + kGrain));
      }
    });
  });
}

void RayCaster::cast_only(GeometryId only, const RayBatch& rays, std::vector<Hit>& hits) const {
  if (only < 0 || static_cast<size_t>(only) >= impl_->entries.size())
    throw InputError("ray caster: no geometry " + std::to_string(only));
  if (hits.size() < rays.size()) hits.resize(rays.size());
  constexpr size_t kGrain = 16 * 32;
  parallel((rays.size() + kGrain - 1) / kGrain, 1, [&](size_t k0, size_t k1) {
    impl_->cast_block(rays, hits, k0 * kGrain, std::min(rays.size(), k1 * kGrain), only);
  });
}

void RayCaster::cast_serial(const RayBatch& rays, std::vector<Hit>& hits, size_t begin, size_t end) const {
  end = std::min(end, rays.size());
  if (hits.size() < rays.size()) throw InputError("ray caster: hit buffer smaller than the ray batch");
  if (begin < end) impl_->cast_block(rays, hits, begin, end);
}

void RayCaster::parallel(size_t n, size_t grain, const std::function<void(size_t, size_t)>& fn) const {
  if (n == 0) return;
  grain = std::max<size_t>(1, grain);
  impl_->arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, grain),
                      [&](const tbb::blocked_range<size_t>& r) { fn(r.begin(), r.end()); });
  });
}

HitLabels RayCaster::labels(const Hit& hit) const {
  HitLabels out;
  if (!hit.hit()) return out;
  const Entry& e = impl_->entries[hit.geometry];
  out.semantic = e.labels.semantic;
  out.instance_id = e.labels.instance_id;
  out.reflectivity = e.labels.reflectivity;
  // Embree's (u, v) weight vertices 1 and 2; vertex 0 gets 1 - u - v.
  const float w[3] = {1.0f - hit.u - hit.v, hit.u, hit.v};
  const int k = w[0] >= w[1] && w[0] >= w[2] ? 0 : (w[1] >= w[2] ? 1 : 2);
  const uint32_t* tri = &e.triangles[3 * static_cast<size_t>(hit.primitive)];
  out.nearest_vertex = static_cast<int32_t>(tri[k]);
  if (!e.labels.vertex_part.empty()) out.body_part = e.labels.vertex_part[tri[k]];
  if (!e.labels.vertex_reflectivity.empty()) {
    const auto& r = e.labels.vertex_reflectivity;
    out.reflectivity = w[0] * r[tri[0]] + w[1] * r[tri[1]] + w[2] * r[tri[2]];
  }
  return out;
}

const SurfaceLabels& RayCaster::surface(GeometryId id) const {
  return impl_->entries.at(id).labels;
}
size_t RayCaster::geometry_count() const {
  return impl_->entries.size();
}
size_t RayCaster::triangle_count() const {
  size_t n = 0;
  for (const auto& e : impl_->entries) n += e.triangles.size() / 3;
  return n;
}
const RayCaster::Options& RayCaster::options() const {
  return impl_->options;
}

}  // namespace bml::sensors
