#include "bml/sensors/demo_scene.hpp"

#include <cmath>
#include <memory>

namespace bml::sensors {

TriangleMesh make_box(const Eigen::Vector3f& c, const Eigen::Vector3f& h) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) {
    m.add_vertex(
        c + Eigen::Vector3f((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z()));
  }
  static const uint32_t kFaces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                                         {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& f : kFaces) m.add_triangle(f[0], f[1], f[2]);
  return m;
}

TriangleMesh make_ellipsoid(const Eigen::Vector3f& c, const Eigen::Vector3f& r, int rings, int segments) {
  TriangleMesh m;
  // Latitude rings between the poles, then the two pole vertices.
  for (int i = 1; i < rings; ++i) {
    const float th = static_cast<float>(M_PI) * i / rings;
    for (int j = 0; j < segments; ++j) {
      const float ph = 2.0f * static_cast<float>(M_PI) * j / segments;
      m.add_vertex(c + Eigen::Vector3f(r.x() * std::sin(th) * std::cos(ph),
                                       r.y() * std::sin(th) * std::sin(ph), r.z() * std::cos(th)));
    }
  }
  const auto top = static_cast<uint32_t>(m.vertex_count());
  m.add_vertex(c + Eigen::Vector3f(0, 0, r.z()));
  m.add_vertex(c - Eigen::Vector3f(0, 0, r.z()));
  auto at = [&](int i, int j) { return static_cast<uint32_t>((i - 1) * segments + (j % segments)); };
  for (int j = 0; j < segments; ++j) {
    m.add_triangle(top, at(1, j), at(1, j + 1));
    m.add_triangle(top + 1, at(rings - 1, j + 1), at(rings - 1, j));
  }
  for (int i = 1; i + 1 < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      m.add_triangle(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      m.add_triangle(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  }
  return m;
}

namespace {

// Figure parts: centre, radii, pivot (joint) and swing sign (+1 leg / -1 arm, 0 rigid).
struct PartSpec {
  Eigen::Vector3f centre, radii, pivot;
  float swing;
};
const PartSpec kParts[] = {
    {{0.0f, 0.0f, 1.25f}, {0.14f, 0.2f, 0.3f}, {0, 0, 0}, 0.0f},              // torso
    {{0.0f, 0.0f, 1.68f}, {0.1f, 0.09f, 0.12f}, {0, 0, 0}, 0.0f},             // head
    {{0.0f, 0.26f, 1.3f}, {0.05f, 0.05f, 0.16f}, {0, 0.26f, 1.45f}, -1.0f},   // left upper arm
    {{0.0f, 0.26f, 1.0f}, {0.04f, 0.04f, 0.15f}, {0, 0.26f, 1.45f}, -1.0f},   // left forearm
    {{0.0f, -0.26f, 1.3f}, {0.05f, 0.05f, 0.16f}, {0, -0.26f, 1.45f}, 1.0f},  // right upper arm
    {{0.0f, -0.26f, 1.0f}, {0.04f, 0.04f, 0.15f}, {0, -0.26f, 1.45f}, 1.0f},  // right forearm
    {{0.0f, 0.1f, 0.72f}, {0.08f, 0.08f, 0.22f}, {0, 0.1f, 0.95f}, 1.0f},     // left thigh
    {{0.0f, 0.1f, 0.27f}, {0.06f, 0.06f, 0.24f}, {0, 0.1f, 0.95f}, 1.0f},     // left shin
    {{0.0f, -0.1f, 0.72f}, {0.08f, 0.08f, 0.22f}, {0, -0.1f, 0.95f}, -1.0f},  // right thigh
    {{0.0f, -0.1f, 0.27f}, {0.06f, 0.06f, 0.24f}, {0, -0.1f, 0.95f}, -1.0f},  // right shin
};
constexpr int kPartCount = sizeof(kParts) / sizeof(kParts[0]);

}  // namespace

DemoFigure make_demo_figure(int triangles_target) {
  DemoFigure f;
  // rings x segments per part so that the total is close to the target (2 * r * s each).
  const int per_part = std::max(32, triangles_target / kPartCount);
  const int rings = std::max(4, static_cast<int>(std::lround(std::sqrt(per_part / 2.5))));
  const int segments = std::max(4, per_part / (2 * rings));
  for (int p = 0; p < kPartCount; ++p) {
    TriangleMesh part = make_ellipsoid(kParts[p].centre, kParts[p].radii, rings, segments);
    f.vertex_part.insert(f.vertex_part.end(), part.vertex_count(), static_cast<int16_t>(p));
    f.rest.append(part);
    f.parts.push_back({kParts[p].centre, kParts[p].radii});
  }
  return f;
}

void DemoFigure::pose(float phase, const Eigen::Vector3f& at, std::vector<float>& out) const {
  out.resize(rest.vertices.size());
  const float amplitude = 0.5f * std::sin(phase);
  Eigen::Matrix3f rot[3];
  for (int s = 0; s < 3; ++s)
    rot[s] = Eigen::AngleAxisf((s - 1) * amplitude, Eigen::Vector3f::UnitY()).toRotationMatrix();
  for (size_t i = 0; i < rest.vertex_count(); ++i) {
    const PartSpec& part = kParts[vertex_part[i]];
    const Eigen::Vector3f v(rest.vertices[3 * i], rest.vertices[3 * i + 1], rest.vertices[3 * i + 2]);
    const Eigen::Vector3f w = part.pivot + rot[static_cast<int>(part.swing) + 1] * (v - part.pivot) + at;
    out[3 * i] = w.x();
    out[3 * i + 1] = w.y();
    out[3 * i + 2] = w.z();
  }
}

Eigen::AlignedBox3d DemoFigure::bounds(const Eigen::Vector3f& at) const {
  Eigen::AlignedBox3d box;
  for (const PartSpec& p : kParts) {
    if (p.swing == 0.0f) {
      box.extend((p.centre - p.radii + at).cast<double>());
      box.extend((p.centre + p.radii + at).cast<double>());
      continue;
    }
    const double reach = (p.centre - p.pivot).norm() + p.radii.maxCoeff();
    const Eigen::Vector3d c = (p.pivot + at).cast<double>();
    box.extend(c - Eigen::Vector3d::Constant(reach));
    box.extend(c + Eigen::Vector3d::Constant(reach));
  }
  return box;
}

WorldAtTime walking_figure(DemoScene& scene, double speed_m_s, bool cull) {
  auto posed = std::make_shared<std::vector<float>>();
  return [&scene, speed_m_s, cull, posed](const Slice& slice, RayCaster& caster) {
    const Eigen::Vector3f at =
        scene.body.position + Eigen::Vector3f(0, static_cast<float>(speed_m_s * slice.t), 0);
    const bool visible = !cull || slice.may_reach(scene.body.bounds(at));
    caster.set_enabled(scene.figure, visible);
    if (!visible) return;
    scene.body.pose(static_cast<float>(6.0 * slice.t), at, *posed);
    caster.update_vertices(scene.figure, posed->data());
  };
}

DemoScene build_demo_scene(RayCaster& caster, int occluders) {
  DemoScene s;
  // Ground: one 200 m square at z = 0.
  TriangleMesh ground;
  for (float x : {-100.0f, 100.0f})
    for (float y : {-100.0f, 100.0f}) ground.add_vertex({x, y, 0.0f});
  ground.add_triangle(0, 2, 1);
  ground.add_triangle(1, 2, 3);
  SurfaceLabels g;
  g.semantic = SemanticClass::Ground;
  g.reflectivity = 0.2f;
  s.ground = caster.add_static_mesh(ground, g);

  // Four walls 25 m away.
  SurfaceLabels wall;
  wall.semantic = SemanticClass::Wall;
  wall.reflectivity = 0.6f;
  TriangleMesh walls;
  walls.append(make_box({25.0f, 0.0f, 2.0f}, {0.2f, 25.0f, 2.0f}));
  walls.append(make_box({-25.0f, 0.0f, 2.0f}, {0.2f, 25.0f, 2.0f}));
  walls.append(make_box({0.0f, 25.0f, 2.0f}, {25.0f, 0.2f, 2.0f}));
  walls.append(make_box({0.0f, -25.0f, 2.0f}, {25.0f, 0.2f, 2.0f}));
  caster.add_static_mesh(walls, wall);

  // Occluders on a golden-angle spiral; odd ones are rigid instances (movable).
  for (int i = 0; i < occluders; ++i) {
    const float a = 2.39996323f * i + 0.7f;
    const float r = 3.0f + 12.0f * (i + 0.5f) / occluders;
    const Eigen::Vector3f half(0.25f + 0.1f * (i % 4), 0.25f + 0.08f * (i % 3), 0.4f + 0.15f * (i % 5));
    const Eigen::Vector3f centre(r * std::cos(a), r * std::sin(a), half.z());
    if (std::abs(centre.y()) < 1.0f && centre.x() > 0.0f) continue;  // keep the figure visible
    s.boxes.emplace_back(centre, half);
    SurfaceLabels l;
    l.instance_id = 100 + i;
    l.reflectivity = 0.3f + 0.05f * (i % 8);
    if (i % 2 == 1) {
      l.semantic = SemanticClass::DynamicOccluder;
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.translation() = centre.cast<double>();
      s.occluders.push_back(caster.add_rigid_mesh(make_box(Eigen::Vector3f::Zero(), half), l, pose));
    } else {
      l.semantic = SemanticClass::StaticOccluder;
      s.occluders.push_back(caster.add_static_mesh(make_box(centre, half), l));
    }
  }

  // The figure, deforming, 5 m ahead of the sensor.
  s.body = make_demo_figure();
  SurfaceLabels h;
  h.semantic = SemanticClass::Human;
  h.instance_id = 1;
  h.reflectivity = 0.4f;
  h.vertex_part = s.body.vertex_part;
  std::vector<float> posed;
  s.body.pose(0.0f, s.body.position, posed);
  TriangleMesh figure = s.body.rest;
  figure.vertices = posed;
  s.figure = caster.add_deforming_mesh(figure, h);
  caster.commit();
  return s;
}

}  // namespace bml::sensors
