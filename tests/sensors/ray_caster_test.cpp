#include "bml/sensors/ray_caster.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "bml/sensors/builtin_sensors.hpp"
#include "bml/sensors/demo_scene.hpp"

namespace bml::sensors {
namespace {

RayBatch rays_towards(const std::vector<Eigen::Vector3f>& dirs,
                      const Eigen::Vector3f& origin = Eigen::Vector3f::Zero()) {
  RayBatch r;
  r.resize(dirs.size());
  for (size_t i = 0; i < dirs.size(); ++i) {
    const Eigen::Vector3f d = dirs[i].normalized();
    r.ox[i] = origin.x();
    r.oy[i] = origin.y();
    r.oz[i] = origin.z();
    r.dx[i] = d.x();
    r.dy[i] = d.y();
    r.dz[i] = d.z();
  }
  return r;
}

SurfaceLabels labels(SemanticClass c, int instance) {
  SurfaceLabels l;
  l.semantic = c;
  l.instance_id = instance;
  return l;
}

TEST(RayCaster, StaticBoxDistanceNormalAndLabels) {
  RayCaster caster;
  const GeometryId id =
      caster.add_static_mesh(make_box({5, 0, 0}, {0.5f, 1, 1}), labels(SemanticClass::StaticOccluder, 7));
  caster.commit();
  std::vector<Hit> hits;
  caster.cast(rays_towards({{1, 0, 0}, {-1, 0, 0}, {1, 0.1f, 0}}), hits);
  ASSERT_TRUE(hits[0].hit());
  EXPECT_EQ(hits[0].geometry, id);
  EXPECT_NEAR(hits[0].distance, 4.5f, 1e-5f);
  EXPECT_NEAR(hits[0].normal.x(), -1.0f, 1e-6f);
  EXPECT_FALSE(hits[1].hit());
  EXPECT_TRUE(std::isinf(hits[1].distance));
  EXPECT_NEAR(hits[2].distance, 4.5f * std::sqrt(1.0f + 0.01f), 1e-4f);
  const HitLabels l = caster.labels(hits[0]);
  EXPECT_EQ(l.semantic, SemanticClass::StaticOccluder);
  EXPECT_EQ(l.instance_id, 7);
  EXPECT_GE(l.nearest_vertex, 0);
}

TEST(RayCaster, RigidInstanceFollowsItsPoseWithWorldNormals) {
  RayCaster caster;
  const GeometryId id = caster.add_rigid_mesh(make_box({0, 0, 0}, {0.5f, 0.5f, 0.5f}),
                                              labels(SemanticClass::DynamicOccluder, 3),
                                              Eigen::Isometry3d(Eigen::Translation3d(4, 0, 0)));
  caster.commit();
  const RayBatch r = rays_towards({{1, 0, 0}});
  std::vector<Hit> hits;
  caster.cast(r, hits);
  EXPECT_EQ(hits[0].geometry, id);
  EXPECT_NEAR(hits[0].distance, 3.5f, 1e-5f);
  // Turned 45 deg about Z and moved to x = 6: the corner faces the ray.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translate(Eigen::Vector3d(6, 0, 0));
  pose.rotate(Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ()));
  caster.set_pose(id, pose);
  caster.commit();
  caster.cast(rays_towards({{1, 0, 0}, {1, 0.02f, 0}}), hits);
  EXPECT_NEAR(hits[0].distance, 6.0f - 0.5f * std::sqrt(2.0f), 1e-4f);
  // The face hit by the second ray has a world normal at 135 deg (facing back and up in y).
  EXPECT_NEAR(hits[1].normal.x(), -std::sqrt(0.5f), 1e-4f);
  EXPECT_NEAR(hits[1].normal.y(), std::sqrt(0.5f), 1e-4f);
  EXPECT_EQ(caster.labels(hits[1]).semantic, SemanticClass::DynamicOccluder);
}

TEST(RayCaster, DeformingMeshIsRefittedAndLabelsItsParts) {
  RayCaster caster;
  DemoFigure fig = make_demo_figure(2000);
  SurfaceLabels l = labels(SemanticClass::Human, 1);
  l.vertex_part = fig.vertex_part;
  std::vector<float> posed;
  fig.pose(0.0f, {3, 0, 0}, posed);
  TriangleMesh mesh = fig.rest;
  mesh.vertices = posed;
  const GeometryId id = caster.add_deforming_mesh(mesh, l);
  caster.commit();
  // A ray at torso height hits the torso (part 0), at head height the head (part 1).
  const RayBatch r = rays_towards({{1, 0, 0}, {1, 0, 0}}, {0, 0, 1.25f});
  RayBatch r2 = rays_towards({{1, 0, 0}}, {0, 0, 1.68f});
  std::vector<Hit> hits;
  caster.cast(r, hits);
  EXPECT_EQ(hits[0].geometry, id);
  EXPECT_NEAR(hits[0].distance, 3.0f - 0.14f, 0.01f);
  EXPECT_EQ(caster.labels(hits[0]).body_part, 0);
  caster.cast(r2, hits);
  EXPECT_EQ(caster.labels(hits[0]).body_part, 1);
  // Nearest vertex is one of the hit triangle's, and the closest of them to the hit point.
  const HitLabels hl = caster.labels(hits[0]);
  const Eigen::Vector3f p(hits[0].distance, 0, 1.68f);
  float best = 1e9f;
  for (int k = 0; k < 3; ++k) {
    const uint32_t v = mesh.triangles[3 * hits[0].primitive + k];
    best = std::min(best, (Eigen::Vector3f(posed[3 * v], posed[3 * v + 1], posed[3 * v + 2]) - p).norm());
  }
  const int nv = hl.nearest_vertex;
  EXPECT_NEAR((Eigen::Vector3f(posed[3 * nv], posed[3 * nv + 1], posed[3 * nv + 2]) - p).norm(), best, 1e-5f);
  // Move the figure 1 m further: refit.
  fig.pose(0.0f, {4, 0, 0}, posed);
  caster.update_vertices(id, posed.data());
  caster.commit();
  caster.cast(r, hits);
  EXPECT_NEAR(hits[0].distance, 4.0f - 0.14f, 0.01f);
}

TEST(RayCaster, PacketsSingleRaysAndThreadCountsAgree) {
  const SensorModel m = builtin_sensor("os1-64-512x10");
  FiringSchedule s(m);
  RayBatch rays = s.rays();
  for (size_t i = 0; i < rays.size(); ++i) rays.oz[i] += 1.5f;
  std::vector<std::vector<Hit>> results;
  for (RayCaster::Options o : {RayCaster::Options{false, 1, true}, RayCaster::Options{false, 2, true},
                               RayCaster::Options{false, 1, false}, RayCaster::Options{true, 2, true}}) {
    RayCaster caster(o);
    build_demo_scene(caster, 24);
    results.emplace_back();
    caster.cast(rays, results.back());
  }
  size_t hits = 0, differ = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    hits += results[0][i].hit();
    EXPECT_EQ(results[0][i].geometry, results[1][i].geometry);
    EXPECT_EQ(results[0][i].distance, results[1][i].distance);
    differ += results[0][i].geometry != results[2][i].geometry ||
              std::abs(results[0][i].distance - results[2][i].distance) > 1e-4f;
    differ += results[0][i].geometry != results[3][i].geometry;
  }
  EXPECT_GT(hits, rays.size() / 2);
  // Packets and single rays (and robust mode) may differ only on seams.
  EXPECT_LE(differ, 10u);
}

// cast_only sees one geometry (deforming, rigid or static) as the same scene with every other
// geometry disabled does, through everything in front of it.
TEST(RayCaster, CastOnlySeesOneGeometryAsIfItWereAlone) {
  const SensorModel m = builtin_sensor("os1-64-512x10");
  FiringSchedule s(m);
  RayBatch rays = s.rays();
  for (size_t i = 0; i < rays.size(); ++i) rays.oz[i] += 1.5f;
  RayCaster all;
  const DemoScene scene = build_demo_scene(all, 24);
  all.commit();
  std::vector<Hit> first, only, reference;
  all.cast(rays, first);
  // The figure, a static and a rigid (instanced) box, and the ground the boxes hide in part.
  const auto first_of = [&](SemanticClass c) {
    return *std::find_if(scene.occluders.begin(), scene.occluders.end(),
                         [&](GeometryId g) { return all.surface(g).semantic == c; });
  };
  for (const GeometryId id : {scene.figure, first_of(SemanticClass::StaticOccluder),
                              first_of(SemanticClass::DynamicOccluder), scene.ground}) {
    RayCaster alone;
    build_demo_scene(alone, 24);
    for (GeometryId g = 0; g < static_cast<GeometryId>(alone.geometry_count()); ++g) alone.set_enabled(g, g == id);
    alone.commit();
    alone.cast(rays, reference);
    all.cast_only(id, rays, only);
    size_t seen = 0, behind = 0;
    for (size_t i = 0; i < rays.size(); ++i) {
      ASSERT_TRUE(!only[i].hit() || only[i].geometry == id);
      seen += only[i].hit();
      behind += only[i].hit() && first[i].geometry != id;
      EXPECT_EQ(only[i].hit(), reference[i].hit()) << "geometry " << id << ", ray " << i;
      if (only[i].hit() && reference[i].hit()) {
        EXPECT_NEAR(only[i].distance, reference[i].distance, 1e-4f);
      }
    }
    EXPECT_GT(seen, 20u) << "geometry " << id;
    if (id == scene.ground) {
      EXPECT_GT(behind, 1000u);
    }
  }
  EXPECT_THROW(all.cast_only(999, rays, only), InputError);
}

TEST(RayCaster, RejectsBadMeshes) {
  RayCaster caster;
  TriangleMesh m = make_box({0, 0, 0}, {1, 1, 1});
  m.triangles[5] = 99;
  EXPECT_THROW(caster.add_static_mesh(m, {}), InputError);
  EXPECT_THROW(caster.add_static_mesh(TriangleMesh{}, {}), InputError);
  EXPECT_THROW(caster.set_pose(0, Eigen::Isometry3d::Identity()), InputError);
}

}  // namespace
}  // namespace bml::sensors

namespace bml::sensors {
namespace {

TEST(DemoScene, HasATenThousandTriangleFigureAndTwentyOccluders) {
  RayCaster caster;
  const DemoScene s = build_demo_scene(caster, 24);
  EXPECT_GE(s.occluders.size(), 20u);
  EXPECT_NEAR(static_cast<double>(s.body.rest.triangle_count()), 10000.0, 1000.0);
  EXPECT_EQ(s.body.vertex_part.size(), s.body.rest.vertex_count());
  EXPECT_EQ(s.body.parts.size(), 10u);
  EXPECT_EQ(caster.surface(s.figure).semantic, SemanticClass::Human);
  EXPECT_EQ(caster.surface(s.ground).semantic, SemanticClass::Ground);
}

}  // namespace
}  // namespace bml::sensors

namespace bml::sensors {
namespace {

TEST(RayCaster, PerVertexReflectivityIsInterpolatedAtTheHit) {
  TriangleMesh tri;
  tri.add_vertex({2, -1, -1});
  tri.add_vertex({2, 1, -1});
  tri.add_vertex({2, -1, 1});
  tri.add_triangle(0, 1, 2);
  SurfaceLabels l;
  l.vertex_reflectivity = {0.0f, 1.0f, 0.5f};
  l.vertex_part = {4, 5, 6};
  RayCaster caster;
  caster.add_static_mesh(tri, l);
  caster.commit();
  // Aim at barycentric (0.25, 0.5) of vertices 1 and 2: point (2, -0.5, 0).
  std::vector<Hit> hits;
  caster.cast(rays_towards({{2, -0.5f, 0}}), hits);
  ASSERT_TRUE(hits[0].hit());
  const HitLabels hl = caster.labels(hits[0]);
  EXPECT_NEAR(hits[0].u, 0.25f, 1e-5f);
  EXPECT_NEAR(hits[0].v, 0.5f, 1e-5f);
  EXPECT_NEAR(hl.reflectivity, 0.25f * 1.0f + 0.5f * 0.5f, 1e-5f);
  EXPECT_EQ(hl.nearest_vertex, 2);
  EXPECT_EQ(hl.body_part, 6);
  SurfaceLabels bad;
  bad.vertex_part = {1};
  EXPECT_THROW(caster.add_static_mesh(tri, bad), InputError);
}

}  // namespace
}  // namespace bml::sensors
