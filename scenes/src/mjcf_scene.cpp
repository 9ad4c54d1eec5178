#include "bml/scenes/mjcf_scene.hpp"

#include <fmt/format.h>

namespace bml::scenes {
namespace {

std::string quat(const Eigen::Isometry3d& t) {
  const Eigen::Quaterniond q(t.rotation());
  return fmt::format("{:.9g} {:.9g} {:.9g} {:.9g}", q.w(), q.x(), q.y(), q.z());
}

}  // namespace

std::string scene_mjcf(const Layout& layout, const MjcfSceneOptions& o) {
  std::string xml = fmt::format(
      "<mujoco model=\"bml_scene\">\n  <option timestep=\"{:.6g}\" gravity=\"0 0 -9.81\"/>\n  <worldbody>\n"
      "    <geom name=\"ground\" type=\"plane\" size=\"200 200 0.1\"/>\n",
      o.timestep_s);
  // Static boxes are world geoms; dynamic ones free bodies (MuJoCo box size is half extents, centred).
  for (const auto& b : layout.boxes) {
    const Eigen::Vector3d c = b.world_from_box * Eigen::Vector3d(0, 0, b.size.z() / 2);
    const std::string geom = fmt::format("type=\"box\" size=\"{:.9g} {:.9g} {:.9g}\"", b.size.x() / 2,
                                         b.size.y() / 2, b.size.z() / 2);
    if (!b.dynamic) {
      xml += fmt::format("    <geom name=\"{}\" {} pos=\"{:.9g} {:.9g} {:.9g}\" quat=\"{}\"/>\n", b.name,
                         geom, c.x(), c.y(), c.z(), quat(b.world_from_box));
    } else {
      xml += fmt::format(
          "    <body name=\"{}\" pos=\"{:.9g} {:.9g} {:.9g}\" quat=\"{}\">\n      <freejoint/>\n"
          "      <geom {} density=\"{:.6g}\"/>\n    </body>\n",
          b.name, c.x(), c.y(), c.z(), quat(b.world_from_box), geom, o.box_density);
    }
  }
  // The subject's kinematic proxy (capsule centre at half height), moved with the pelvis by the simulator.
  const Eigen::Vector3d p = layout.world_from_body.translation();
  xml += fmt::format(
      "    <body name=\"subject_proxy\" mocap=\"true\" pos=\"{:.9g} {:.9g} {:.9g}\">\n"
      "      <geom type=\"capsule\" size=\"0.2\" fromto=\"0 0 -{:.6g} 0 0 {:.6g}\"/>\n    </body>\n",
      p.x(), p.y(), o.subject_height_m / 2, o.subject_height_m / 2 - 0.2, o.subject_height_m / 2 - 0.2);
  xml += "  </worldbody>\n</mujoco>\n";
  return xml;
}

}  // namespace bml::scenes
