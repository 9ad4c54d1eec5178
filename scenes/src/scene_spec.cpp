#include "bml/scenes/scene_spec.hpp"

#include <fmt/format.h>

#include <cmath>

#include "bml/bodies/skeleton.hpp"
#include "bml/core/error.hpp"
#include "bml/scenes/mesh_asset.hpp"

namespace bml::scenes {

void validate(const SceneSpec& s) {
  auto fail = [](const std::string& what) { throw InputError("scene: " + what); };
  for (size_t i = 0; i < s.occluders.size(); ++i) {
    const auto& o = s.occluders[i];
    if (o.size_m.size() != 3) fail("occluders." + std::to_string(i) + ".size_m: expected 3 values");
    if (o.position_m.size() != 3) fail("occluders." + std::to_string(i) + ".position_m: expected 3 values");
    if (o.kind == "mesh" && o.mesh_file.empty()) fail("occluders." + std::to_string(i) + ".mesh_file: needed for kind: mesh");
    if (o.path_m.size() % 2 || o.path_m.size() == 2)
      fail("occluders." + std::to_string(i) + ".path_m: expected x, y pairs of at least two points");
    if (!o.path_m.empty() && o.dynamic)
      fail("occluders." + std::to_string(i) + ": a path and dynamic: true exclude each other");
    // Imported now (and cached), so a bad asset stops the run before anything is written.
    if (o.kind == "mesh") (void)load_mesh_asset({o.mesh_file.resolved, o.scale, o.up_axis});
  }
  if (s.clutter.min_radius_m > s.clutter.max_radius_m)
    fail("clutter.min_radius_m is above clutter.max_radius_m");
  if (s.clutter.min_size_m > s.clutter.max_size_m) fail("clutter.min_size_m is above clutter.max_size_m");
  if (s.pedestrians.min_radius_m > s.pedestrians.max_radius_m)
    fail("pedestrians.min_radius_m is above pedestrians.max_radius_m");
  if (s.pedestrians.count > 0 && s.pedestrians.motion == "bvh" && s.pedestrians.motion_file.empty())
    fail("pedestrians.motion_file: needed for motion: bvh");
  if (s.subject.min_distance_m > s.subject.max_distance_m)
    fail("subject.min_distance_m is above subject.max_distance_m");
  if (s.mount.min_height_m > s.mount.max_height_m) fail("mount.min_height_m is above mount.max_height_m");
  if (!s.subject.part_reflectivity.empty() && s.subject.part_reflectivity.size() != 24)
    fail("subject.part_reflectivity: expected 24 values (one per SMPL body part), got " +
         std::to_string(s.subject.part_reflectivity.size()));
  // A terrain grid must hold the subject's area, the clutter and the explicit occluders: MuJoCo's
  // height field ends at its border.
  const auto& g = s.ground;
  if (g.kind != "plane") {
    const auto need = [&](double reach, const std::string& what) {
      if (reach > g.extent_m)
        fail(fmt::format("ground.extent_m: {} reaches {:.1f} m from the sensor, beyond the terrain grid's {:.1f} m",
                         what, reach, g.extent_m));
    };
    if (2 * g.extent_m / g.cell_m > 4000) fail("ground.cell_m: more than 4000 x 4000 terrain cells");
    if (g.kind == "heightfield" && g.cell_m > 0.3 * g.wavelength_m / 2)
      fail("ground.cell_m: above half the shortest bump wavelength (0.3 x wavelength_m)");
    need(s.subject.max_distance_m + 5.0, "subject.max_distance_m plus the subject's walking area");
    if (s.clutter.count > 0) need(s.clutter.max_radius_m + s.clutter.max_size_m, "clutter.max_radius_m");
    for (size_t i = 0; i < s.occluders.size(); ++i) {
      const auto& o = s.occluders[i];
      need(std::hypot(o.position_m[0], o.position_m[1]), "occluders." + std::to_string(i) + ".position_m");
      for (size_t k = 0; k + 1 < o.path_m.size(); k += 2)
        need(std::hypot(o.path_m[k], o.path_m[k + 1]), "occluders." + std::to_string(i) + ".path_m");
    }
  }
  if (s.occlusion.mode == "joints") {
    if (s.occlusion.joints.empty()) fail("occlusion.joints: name at least one joint for mode: joints");
    for (const auto& j : s.occlusion.joints)
      if (bodies::joint_index(j) < 0) fail("occlusion.joints: '" + j + "' is not an SMPL joint name");
  }
  const auto& q = s.occlusion.schedule;
  if (!q.empty()) {
    if (q.size() % 2 || q[0] != 0.0) fail("occlusion.schedule: expected 0, r0, t1, r1, ... (time, target pairs from 0 s)");
    for (size_t k = 0; k < q.size(); k += 2) {
      if (k > 0 && !(q[k] > q[k - 2])) fail("occlusion.schedule: times must increase");
      if (!(q[k + 1] >= 0 && q[k + 1] <= 0.9)) fail("occlusion.schedule: targets must lie in [0, 0.9]");
    }
  }
  if (s.subject.motion == "bvh" && s.subject.motion_file.empty())
    fail("subject.motion_file: needed for motion: bvh");
}

}  // namespace bml::scenes
