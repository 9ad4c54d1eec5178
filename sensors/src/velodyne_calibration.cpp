// Velodyne calibration YAML as read by the ROS velodyne_pointcloud driver: `lasers:` (or a
// top-level sequence) of maps with laser_id, vert_correction and rot_correction in radians and
// optional offsets in metres; `num_lasers` and `distance_resolution` at the top level.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>

#include "bml/sensors/builtin_sensors.hpp"
#include "bml/sensors/calibration.hpp"
#include "calibration_util.hpp"

namespace bml::sensors {
namespace {

class Reader {
 public:
  explicit Reader(std::filesystem::path file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& what) const {
    const YAML::Mark mark = at.Mark();
    if (mark.is_null()) detail::fail(file_, "top level", what);
    throw InputError(Location{file_.string(), mark.line + 1, mark.column + 1}, what);
  }

  double number(const YAML::Node& map, const std::string& key, bool required, double fallback) const {
    const YAML::Node v = map[key];
    if (!v) {
      if (required) fail(map, "missing '" + key + "'");
      return fallback;
    }
    if (!v.IsScalar()) fail(v, "'" + key + "' must be a number");
    double d = 0.0;
    if (!YAML::convert<double>::decode(v, d) || !std::isfinite(d)) {
      fail(v, "'" + key + "' must be a finite number, got '" + v.Scalar() + "'");
    }
    return d;
  }

 private:
  std::filesystem::path file_;
};

}  // namespace

SensorModel load_velodyne_calibration(const std::filesystem::path& file) {
  const std::string text = detail::read_text(file);
  Reader rd(file);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(Location{file.string(), e.mark.line + 1, e.mark.column + 1}, "invalid YAML: " + e.msg);
  }

  // The laser list, nested under `lasers:` or at the top level.
  YAML::Node lasers;
  if (root.IsMap()) {
    lasers = root["lasers"];
    if (!lasers) detail::fail(file, "top level", "missing 'lasers'");
  } else if (root.IsSequence()) {
    lasers = root;
  } else {
    detail::fail(file, "top level", "expected a map with 'lasers' or a sequence of lasers");
  }
  if (!lasers.IsSequence() || lasers.size() == 0) rd.fail(lasers, "'lasers' must be a non-empty sequence");
  const int n = static_cast<int>(lasers.size());
  if (root.IsMap() && root["num_lasers"]) {
    const double declared = rd.number(root, "num_lasers", true, 0);
    if (declared != n) {
      rd.fail(root["num_lasers"],
              "num_lasers is " + root["num_lasers"].Scalar() + " but 'lasers' lists " + std::to_string(n));
    }
  }
  double resolution = 0.002;
  if (root.IsMap() && root["distance_resolution"]) {
    resolution = rd.number(root, "distance_resolution", true, 0);
    if (!(resolution > 0.0 && resolution < 1.0)) rd.fail(root["distance_resolution"], "must be in (0, 1) m");
  }

  // Timing and ranges from the built-in model with the same laser count (else VLP-16's
  // ranges with simultaneous firing).
  const char* preset = n == 16    ? "vlp-16"
                       : n == 32  ? "hdl-32e"
                       : n == 64  ? "hdl-64e"
                       : n == 128 ? "vls-128"
                                  : nullptr;
  SensorModel m = builtin_sensor(preset ? preset : "vlp-16");
  auto preset_beam = [&](int id) {
    Beam b;
    b.divergence_h_rad = m.beams[0].divergence_h_rad;
    b.divergence_v_rad = m.beams[0].divergence_v_rad;
    return preset ? m.beams[id] : b;
  };

  // Per laser: angles (rad), offsets (m); time from the preset's firing order by laser_id.
  std::vector<Beam> beams(n);
  std::set<int> seen;
  for (int i = 0; i < n; ++i) {
    const YAML::Node l = lasers[i];
    if (!l.IsMap()) rd.fail(l, "laser " + std::to_string(i) + " must be a map");
    const double id_d = rd.number(l, "laser_id", true, 0);
    // Range first: casting a double beyond int is undefined (found by fuzzing).
    if (!(id_d >= 0 && id_d < n) || id_d != std::floor(id_d))
      rd.fail(l["laser_id"], "laser_id must be an integer in 0.." + std::to_string(n - 1));
    const int id = static_cast<int>(id_d);
    if (!seen.insert(id).second) rd.fail(l["laser_id"], "duplicate laser_id " + std::to_string(id));
    const double vert = rd.number(l, "vert_correction", true, 0);
    const double rot = rd.number(l, "rot_correction", true, 0);
    if (std::abs(vert) > M_PI / 2) rd.fail(l["vert_correction"], "beyond +-pi/2 rad (degrees given?)");
    if (std::abs(rot) > M_PI) rd.fail(l["rot_correction"], "beyond +-pi rad (degrees given?)");
    const double v_off = rd.number(l, "vert_offset_correction", false, 0.0);
    const double h_off = rd.number(l, "horiz_offset_correction", false, 0.0);
    if (std::abs(v_off) > 1.0 || std::abs(h_off) > 1.0) rd.fail(l, "offset corrections beyond 1 m");
    Beam& b = beams[i];
    b.elevation_rad = vert;
    // The driver subtracts rot_correction from its clockwise azimuth: +ccw here.
    b.azimuth_offset_rad = rot;
    // The horizontal offset is perpendicular to the beam, to its left.
    b.origin_m = Eigen::Vector3d(-h_off * std::sin(rot), h_off * std::cos(rot), v_off);
    const Beam like = preset_beam(id);
    b.time_offset_s = like.time_offset_s;
    b.divergence_h_rad = like.divergence_h_rad;
    b.divergence_v_rad = like.divergence_v_rad;
  }
  m.name = file.stem().string();
  m.beams = BeamTable(std::move(beams));
  m.range_quantum_m = resolution;
  detail::finish(m, file);
  return m;
}

}  // namespace bml::sensors
