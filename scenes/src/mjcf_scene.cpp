#include "bml/scenes/mjcf_scene.hpp"

#include <fmt/format.h>

#include <bml/bodies/mjcf_humanoid.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>

namespace bml::scenes {
namespace {

std::string quat(const Eigen::Isometry3d& t) {
  const Eigen::Quaterniond q(t.rotation());
  return fmt::format("{:.9g} {:.9g} {:.9g} {:.9g}", q.w(), q.x(), q.y(), q.z());
}

// The mesh's vertices extreme along `directions` directions spread over the sphere: their convex
// hull (what MuJoCo collides a mesh geom with) approaches the mesh's, and stays small and bounded.
std::vector<Eigen::Vector3f> support_points(const sensors::TriangleMesh& m, int directions) {
  std::set<size_t> chosen;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < directions; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / directions, r = std::sqrt(1.0 - z * z);
    const Eigen::Vector3f d(static_cast<float>(r * std::cos(golden * i)), static_cast<float>(r * std::sin(golden * i)),
                            static_cast<float>(z));
    size_t best = 0;
    float top = -INFINITY;
    for (size_t k = 0; k < m.vertex_count(); ++k) {
      const float s = d.dot(Eigen::Vector3f::Map(&m.vertices[3 * k]));
      if (s > top) top = s, best = k;
    }
    chosen.insert(best);
  }
  std::vector<Eigen::Vector3f> out;
  for (size_t k : chosen) out.emplace_back(Eigen::Vector3f::Map(&m.vertices[3 * k]));
  return out;
}

// MuJoCo's geom of a mesh occluder, in its base frame: the support points' hull, or a box around a
// flat mesh (a hull needs volume).
std::string mesh_geom(const Occluder& o, const std::string& asset) {
  constexpr double kThin = 0.01;
  if (o.size.minCoeff() < kThin) {
    Eigen::AlignedBox3f box;
    for (size_t k = 0; k < o.mesh->vertex_count(); ++k) box.extend(Eigen::Vector3f::Map(&o.mesh->vertices[3 * k]));
    const Eigen::Vector3d c = box.center().cast<double>();
    const Eigen::Vector3d h = (o.size / 2).cwiseMax(kThin / 2);
    return fmt::format("type=\"box\" size=\"{:.9g} {:.9g} {:.9g}\" pos=\"{:.9g} {:.9g} {:.9g}\"", h.x(), h.y(), h.z(),
                       c.x(), c.y(), c.z());
  }
  return fmt::format("type=\"mesh\" mesh=\"{}\"", asset);
}

// MuJoCo's custom height field file: int32 rows, int32 columns, then float32 heights row by row
// (row 0 at y = -extent); MuJoCo normalises them to [0, 1] and scales by the size's elevation.
std::string hfield_file(const Terrain& t) {
  const int32_t n[2] = {t.samples(), t.samples()};
  std::string bytes(reinterpret_cast<const char*>(n), sizeof n);
  bytes.append(reinterpret_cast<const char*>(t.heights().data()), t.heights().size() * sizeof(float));
  return bytes;
}

}  // namespace

MjcfScene scene_mjcf(const Layout& layout, const MjcfSceneOptions& o) {
  MjcfScene scene;
  std::string xml = fmt::format("<mujoco model=\"bml_scene\">\n  <option timestep=\"{:.6g}\" gravity=\"0 0 -9.81\"/>\n",
                                o.timestep_s);
  // Mesh occluders' collision hulls as inline mesh assets.
  std::string assets;
  for (const auto& b : layout.occluders) {
    if (!b.mesh || b.size.minCoeff() < 0.01) continue;
    assets += fmt::format("    <mesh name=\"{}_hull\" vertex=\"", b.name);
    for (const auto& p : support_points(*b.mesh, o.hull_directions))
      assets += fmt::format("{:.7g} {:.7g} {:.7g} ", p.x(), p.y(), p.z());
    assets.back() = '"';
    assets += "/>\n";
  }
  // The terrain's height field, its lowest sample at the geom's z. A box on a height field makes
  // many more contacts than on a plane: room for them.
  const Terrain& terrain = layout.terrain;
  double low = 0;
  if (!terrain.flat() || o.subject_body) {
    const auto dynamic = std::count_if(layout.occluders.begin(), layout.occluders.end(),
                                       [](const Occluder& b) { return b.dynamic; });
    const long contacts = 100 + 64 * static_cast<long>(dynamic) + (o.subject_body ? 200 : 0);
    xml += fmt::format("  <size nconmax=\"{}\" njmax=\"{}\"/>\n", contacts, 6 * contacts);
  }
  if (!terrain.flat()) {
    const auto [lo, hi] = std::minmax_element(terrain.heights().begin(), terrain.heights().end());
    low = *lo;
    scene.files["terrain.hfield"] = hfield_file(terrain);
    assets += fmt::format("    <hfield name=\"terrain\" file=\"terrain.hfield\" size=\"{:.9g} {:.9g} {:.9g} 1\"/>\n",
                          terrain.extent(), terrain.extent(), std::max(1e-3, double(*hi) - double(*lo)));
  }
  if (!assets.empty()) xml += "  <asset>\n" + assets + "  </asset>\n";
  xml += terrain.flat() ? "  <worldbody>\n    <geom name=\"ground\" type=\"plane\" size=\"200 200 0.1\"/>\n"
                        : fmt::format("  <worldbody>\n    <geom name=\"ground\" type=\"hfield\" hfield=\"terrain\" "
                                      "pos=\"0 0 {:.9g}\"/>\n",
                                      low);
  // Static occluders are fixed bodies, kinematic ones mocap bodies, dynamic ones free bodies. Box bodies sit at the box centre
  // (MuJoCo box sizes are half extents, centred), mesh bodies at the base frame.
  for (const auto& b : layout.occluders) {
    const Eigen::Vector3d c = b.mesh ? b.world_from_base.translation()
                                     : Eigen::Vector3d(b.world_from_base * Eigen::Vector3d(0, 0, b.size.z() / 2));
    const std::string geom = b.mesh ? mesh_geom(b, b.name + "_hull")
                                    : fmt::format("type=\"box\" size=\"{:.9g} {:.9g} {:.9g}\"", b.size.x() / 2,
                                                  b.size.y() / 2, b.size.z() / 2);
    if (b.kinematic()) {
      xml += fmt::format(
          "    <body name=\"{}\" mocap=\"true\" pos=\"{:.9g} {:.9g} {:.9g}\" quat=\"{}\">\n      <geom {}/>\n    </body>\n",
          b.name, c.x(), c.y(), c.z(), quat(b.world_from_base), geom);
    } else if (!b.dynamic) {
      xml += fmt::format("    <body name=\"{}\" pos=\"{:.9g} {:.9g} {:.9g}\" quat=\"{}\">\n      <geom {}/>\n    </body>\n",
                         b.name, c.x(), c.y(), c.z(), quat(b.world_from_base), geom);
    } else {
      xml += fmt::format(
          "    <body name=\"{}\" pos=\"{:.9g} {:.9g} {:.9g}\" quat=\"{}\">\n      <freejoint/>\n"
          "      <geom {} density=\"{:.6g}\"/>\n    </body>\n",
          b.name, c.x(), c.y(), c.z(), quat(b.world_from_base), geom, o.density);
    }
  }
  // The subject: a humanoid tracking its motion, or a kinematic proxy (capsule centre at half
  // height) moved with the pelvis by the simulator.
  const Eigen::Vector3d p = layout.world_from_body.translation();
  const double proxy_z = terrain.height(p.x(), p.y()) + o.subject_height_m / 2;
  if (o.subject_body) {
    const Eigen::Vector3d pelvis = layout.world_from_body * o.subject_body->rest_joints(layout.beta).row(0).transpose();
    xml += bodies::mjcf_humanoid_body(*o.subject_body, layout.beta, "subject_",
                                      pelvis + Eigen::Vector3d(0, 0, terrain.height(p.x(), p.y())));
  } else {
    xml += fmt::format(
        "    <body name=\"subject_proxy\" mocap=\"true\" pos=\"{:.9g} {:.9g} {:.9g}\">\n"
        "      <geom type=\"capsule\" size=\"0.2\" fromto=\"0 0 -{:.6g} 0 0 {:.6g}\"/>\n    </body>\n",
        p.x(), p.y(), proxy_z, o.subject_height_m / 2 - 0.2, o.subject_height_m / 2 - 0.2);
  }
  // Pedestrians' proxies, moved with their pelvis the same way.
  for (const auto& w : layout.pedestrians) {
    const Eigen::Vector3d q = w.world_from_body.translation();
    xml += fmt::format(
        "    <body name=\"{}_proxy\" mocap=\"true\" pos=\"{:.9g} {:.9g} {:.9g}\">\n"
        "      <geom type=\"capsule\" size=\"0.2\" fromto=\"0 0 -{:.6g} 0 0 {:.6g}\"/>\n    </body>\n",
        w.name, q.x(), q.y(), terrain.height(q.x(), q.y()) + o.subject_height_m / 2, o.subject_height_m / 2 - 0.2,
        o.subject_height_m / 2 - 0.2);
  }
  xml += "  </worldbody>\n</mujoco>\n";
  scene.xml = std::move(xml);
  return scene;
}

}  // namespace bml::scenes
