// Hesai angle-correction CSV (tier4/nebula): a header line, then "id, elevation, azimuth" in
// degrees per channel (azimuth clockwise).
#include <cmath>
#include <cstdlib>
#include <set>
#include <sstream>

#include "bml/sensors/builtin_sensors.hpp"
#include "bml/sensors/calibration.hpp"
#include "calibration_util.hpp"

namespace bml::sensors {
namespace {

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  const size_t b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

// Parses the whole field as a finite number.
bool parse_number(const std::string& field, double& out) {
  const std::string f = trim(field);
  if (f.empty()) return false;
  char* end = nullptr;
  out = std::strtod(f.c_str(), &end);
  return end == f.c_str() + f.size() && std::isfinite(out);
}

}  // namespace

SensorModel load_hesai_calibration(const std::filesystem::path& file) {
  const std::string text = detail::read_text(file, size_t{1} << 20);
  std::istringstream in(text);
  std::string line;
  std::vector<Beam> beams;
  std::set<long> ids;
  int line_no = 0;
  bool header_seen = false;
  constexpr double kDeg = M_PI / 180.0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    std::vector<std::string> fields;
    std::stringstream ls(t);
    for (std::string f; std::getline(ls, f, ',');) fields.push_back(f);
    double id = 0, el = 0, az = 0;
    const bool numeric = fields.size() >= 3 && parse_number(fields[0], id);
    // One header line is allowed before the first channel.
    if (!numeric && !header_seen && beams.empty()) {
      header_seen = true;
      continue;
    }
    const Location at{file.string(), line_no, 0};
    if (fields.size() < 3)
      throw InputError(at,
                       "expected 'id, elevation, azimuth', got " + std::to_string(fields.size()) + " fields");
    if (!numeric || id != std::floor(id) || id < 0 || id > 1024)
      throw InputError(at, "channel id must be an integer in 0..1024");
    if (!parse_number(fields[1], el) || std::abs(el) > 90.0)
      throw InputError(at, "elevation must be a number in [-90, 90] deg");
    if (!parse_number(fields[2], az) || std::abs(az) > 180.0)
      throw InputError(at, "azimuth must be a number in [-180, 180] deg");
    if (!ids.insert(static_cast<long>(id)).second) throw InputError(at, "duplicate channel id " + fields[0]);
    Beam b;
    b.elevation_rad = el * kDeg;
    b.azimuth_offset_rad = -az * kDeg;
    beams.push_back(b);
  }
  if (beams.empty()) detail::fail(file, "top level", "no channels");
  if (beams.size() > 512) detail::fail(file, "top level", "more than 512 channels");

  // Timing and ranges of the Pandar preset; the unit's angles.
  SensorModel m = builtin_sensor(beams.size() > 64 ? "pandar128" : "pandar64");
  const double div_h = m.beams[0].divergence_h_rad, div_v = m.beams[0].divergence_v_rad;
  m.name = file.stem().string();
  m.beams = BeamTable(std::move(beams));
  m.beams.set_divergence(div_h, div_v);
  detail::finish(m, file);
  return m;
}

}  // namespace bml::sensors
