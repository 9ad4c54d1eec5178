// Ouster metadata JSON: the legacy flat layout (firmware 1.x, early 2.x) and the current layout
// nested under beam_intrinsics / lidar_data_format / config_params / sensor_info.
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "bml/sensors/builtin_sensors.hpp"
#include "bml/sensors/calibration.hpp"
#include "calibration_util.hpp"

namespace bml::sensors {
namespace {

using nlohmann::json;
constexpr double kDeg = M_PI / 180.0;

// Keys that only the current (nested) layout has at the top level.
const std::set<std::string> kCurrentSections = {"beam_intrinsics", "lidar_data_format", "config_params",
                                                "sensor_info",     "lidar_intrinsics",  "imu_intrinsics"};
// Keys that only the legacy layout has at the top level.
const std::set<std::string> kLegacyKeys = {"beam_altitude_angles",
                                           "beam_azimuth_angles",
                                           "data_format",
                                           "lidar_mode",
                                           "prod_line",
                                           "lidar_to_sensor_transform",
                                           "imu_to_sensor_transform",
                                           "lidar_origin_to_beam_origin_mm",
                                           "build_rev"};

class Reader {
 public:
  explicit Reader(std::filesystem::path file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& place, const std::string& what) const {
    detail::fail(file_, place, what);
  }

  const json& member(const json& obj, const std::string& parent, const std::string& key) const {
    const std::string place = parent.empty() ? key : parent + "." + key;
    if (!obj.is_object()) fail(parent.empty() ? "top level" : parent, "is not an object");
    auto it = obj.find(key);
    if (it == obj.end()) fail(place, "missing");
    return *it;
  }

  double number(const json& v, const std::string& place) const {
    if (!v.is_number()) fail(place, "expected a number, got " + std::string(v.type_name()));
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(place, "not finite");
    return d;
  }

  int integer(const json& v, const std::string& place) const {
    if (!v.is_number_integer()) fail(place, "expected an integer, got " + std::string(v.type_name()));
    const int64_t i = v.get<int64_t>();
    if (i < -1000000 || i > 1000000) fail(place, "out of range");
    return static_cast<int>(i);
  }

  std::vector<double> numbers(const json& v, const std::string& place) const {
    if (!v.is_array()) fail(place, "expected an array, got " + std::string(v.type_name()));
    std::vector<double> out;
    out.reserve(v.size());
    for (size_t i = 0; i < v.size(); ++i) out.push_back(number(v[i], place + "[" + std::to_string(i) + "]"));
    return out;
  }

  std::vector<int> integers(const json& v, const std::string& place) const {
    if (!v.is_array()) fail(place, "expected an array, got " + std::string(v.type_name()));
    std::vector<int> out;
    for (size_t i = 0; i < v.size(); ++i) out.push_back(integer(v[i], place + "[" + std::to_string(i) + "]"));
    return out;
  }

  std::string text(const json& v, const std::string& place) const {
    if (!v.is_string()) fail(place, "expected a string, got " + std::string(v.type_name()));
    return v.get<std::string>();
  }

  // "1024x10" -> columns, rate.
  void lidar_mode(const std::string& mode, const std::string& place, int& columns, int& rate) const {
    char tail = 0;
    if (std::sscanf(mode.c_str(), "%dx%d%c", &columns, &rate, &tail) != 2) {
      fail(place, "expected a mode like \"1024x10\", got \"" + mode + "\"");
    }
    if (columns != 512 && columns != 1024 && columns != 2048 && columns != 4096) {
      fail(place, "columns must be 512, 1024, 2048 or 4096, got " + std::to_string(columns));
    }
    if (rate != 5 && rate != 10 && rate != 20) {
      fail(place, "rate must be 5, 10 or 20 Hz, got " + std::to_string(rate));
    }
  }

  Eigen::Isometry3d transform(const json& v, const std::string& place) const {
    const std::vector<double> m = numbers(v, place);
    if (m.size() != 16) fail(place, "expected 16 numbers (4x4 row-major), got " + std::to_string(m.size()));
    Eigen::Matrix4d t;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) t(r, c) = m[r * 4 + c];
    const Eigen::Matrix3d rot = t.topLeftCorner<3, 3>();
    if ((rot.transpose() * rot - Eigen::Matrix3d::Identity()).norm() > 1e-3 ||
        t.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) {
      fail(place, "not a rigid transform");
    }
    Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
    out.linear() = rot;
    out.translation() = t.topRightCorner<3, 1>() * 1e-3;  // mm -> m
    return out;
  }

  // Required data format fields, in either layout.
  void data_format(const json& fmt, const std::string& place, int& columns, int& pixels,
                   std::vector<int>& shift) const {
    columns = integer(member(fmt, place, "columns_per_frame"), place + ".columns_per_frame");
    pixels = integer(member(fmt, place, "pixels_per_column"), place + ".pixels_per_column");
    integer(member(fmt, place, "columns_per_packet"), place + ".columns_per_packet");
    shift = integers(member(fmt, place, "pixel_shift_by_row"), place + ".pixel_shift_by_row");
    if (pixels < 1 || pixels > 1024) fail(place + ".pixels_per_column", "must be in 1..1024");
    if (static_cast<int>(shift.size()) != pixels) {
      fail(place + ".pixel_shift_by_row", "has " + std::to_string(shift.size()) + " entries for " +
                                              std::to_string(pixels) + " pixels per column");
    }
  }

 private:
  std::filesystem::path file_;
};

}  // namespace

SensorModel load_ouster_metadata(const std::filesystem::path& file) {
  const std::string text = detail::read_text(file);
  Reader rd(file);
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    detail::fail(file, "byte " + std::to_string(e.byte), "invalid JSON");
  } catch (const json::exception& e) {
    // A number beyond double range ("1e999") is out_of_range, not a parse error.
    detail::fail(file, "a number", std::string("invalid JSON: ") + e.what());
  }
  if (!root.is_object()) rd.fail("top level", "expected a JSON object");

  // Layout: current (nested) or legacy (flat), never both.
  bool current = false;
  for (const auto& key : kCurrentSections) current = current || root.contains(key);
  if (current) {
    for (const auto& key : kLegacyKeys) {
      if (root.contains(key)) {
        rd.fail(key, "legacy top-level key in a file of the current layout (garbled metadata)");
      }
    }
  } else if (!root.contains("beam_altitude_angles")) {
    rd.fail("top level", "not Ouster metadata (neither beam_intrinsics nor beam_altitude_angles)");
  } else if (root.contains("calibration_status")) {
    rd.fail("calibration_status", "key of the current layout in a legacy-layout file (garbled metadata)");
  }

  // Beam angles, origin offset, data format, mode and mount from the layout's places.
  std::string p_beams = current ? "beam_intrinsics" : "";
  const json& beams_obj = current ? rd.member(root, "", "beam_intrinsics") : root;
  auto place = [](const std::string& parent, const std::string& key) {
    return parent.empty() ? key : parent + "." + key;
  };
  const std::vector<double> alt = rd.numbers(rd.member(beams_obj, p_beams, "beam_altitude_angles"),
                                             place(p_beams, "beam_altitude_angles"));
  const std::vector<double> az =
      rd.numbers(rd.member(beams_obj, p_beams, "beam_azimuth_angles"), place(p_beams, "beam_azimuth_angles"));
  double origin_mm = 12.163;  // ouster-sdk's default for files that do not say
  if (current || beams_obj.contains("lidar_origin_to_beam_origin_mm")) {
    origin_mm = rd.number(rd.member(beams_obj, p_beams, "lidar_origin_to_beam_origin_mm"),
                          place(p_beams, "lidar_origin_to_beam_origin_mm"));
  }

  int columns = 0, pixels = static_cast<int>(alt.size()), mode_columns = 0, rate = 0;
  std::vector<int> shift;
  std::string prod_line;
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  mount.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  mount.translation() = Eigen::Vector3d(0, 0, 0.03618);
  if (current) {
    rd.data_format(rd.member(root, "", "lidar_data_format"), "lidar_data_format", columns, pixels, shift);
    const json& cfg = rd.member(root, "", "config_params");
    rd.lidar_mode(rd.text(rd.member(cfg, "config_params", "lidar_mode"), "config_params.lidar_mode"),
                  "config_params.lidar_mode", mode_columns, rate);
    const json& info = rd.member(root, "", "sensor_info");
    prod_line = rd.text(rd.member(info, "sensor_info", "prod_line"), "sensor_info.prod_line");
    const json& intr = rd.member(root, "", "lidar_intrinsics");
    mount = rd.transform(rd.member(intr, "lidar_intrinsics", "lidar_to_sensor_transform"),
                         "lidar_intrinsics.lidar_to_sensor_transform");
    rd.member(root, "", "calibration_status");
  } else {
    rd.lidar_mode(rd.text(rd.member(root, "", "lidar_mode"), "lidar_mode"), "lidar_mode", mode_columns, rate);
    columns = mode_columns;
    if (root.contains("data_format"))
      rd.data_format(root["data_format"], "data_format", columns, pixels, shift);
    if (root.contains("prod_line")) prod_line = rd.text(root["prod_line"], "prod_line");
    if (root.contains("lidar_to_sensor_transform")) {
      mount = rd.transform(root["lidar_to_sensor_transform"], "lidar_to_sensor_transform");
    }
  }

  // Consistency of the beam table with the data format and mode.
  const std::string p_alt = place(p_beams, "beam_altitude_angles");
  const std::string p_az = place(p_beams, "beam_azimuth_angles");
  if (alt.empty()) rd.fail(p_alt, "empty");
  if (alt.size() != az.size()) {
    rd.fail(p_az, "has " + std::to_string(az.size()) + " angles but beam_altitude_angles has " +
                      std::to_string(alt.size()));
  }
  if (static_cast<int>(alt.size()) != pixels) {
    rd.fail(p_alt, "has " + std::to_string(alt.size()) + " angles for " + std::to_string(pixels) +
                       " pixels per column");
  }
  if (columns != mode_columns) {
    rd.fail("columns_per_frame", std::to_string(columns) + " disagrees with lidar_mode " +
                                     std::to_string(mode_columns) + "x" + std::to_string(rate));
  }
  double lo = alt[0], hi = alt[0];
  for (size_t i = 0; i < alt.size(); ++i) {
    if (std::abs(alt[i]) > 90.0) rd.fail(p_alt + "[" + std::to_string(i) + "]", "beyond +-90 deg");
    if (std::abs(az[i]) > 45.0) rd.fail(p_az + "[" + std::to_string(i) + "]", "beyond +-45 deg");
    lo = std::min(lo, alt[i]);
    hi = std::max(hi, alt[i]);
  }
  if (alt.size() > 1 && hi - lo < 1e-6) {
    rd.fail(p_alt, hi == 0.0 ? "all zero (uncalibrated sensor)" : "all equal");
  }
  if (!(origin_mm >= 0.0 && origin_mm < 200.0)) {
    rd.fail(place(p_beams, "lidar_origin_to_beam_origin_mm"), "must be in [0, 200) mm");
  }

  // The model: the built-in family's ranges and divergence with this unit's table.
  std::string family = "os1";
  if (prod_line.rfind("OS-0", 0) == 0 || prod_line.rfind("OS0", 0) == 0) family = "os0";
  if (prod_line.rfind("OS-2", 0) == 0 || prod_line.rfind("OS2", 0) == 0) family = "os2";
  const int preset_beams = alt.size() <= 32 ? 32 : alt.size() <= 64 ? 64 : 128;
  SensorModel m = builtin_sensor(family + "-" + std::to_string(preset_beams));
  const double divergence = m.beams[0].divergence_h_rad;
  std::vector<Beam> table(alt.size());
  for (size_t i = 0; i < alt.size(); ++i) {
    table[i].elevation_rad = alt[i] * kDeg;
    table[i].azimuth_offset_rad = -az[i] * kDeg;
    table[i].origin_m = Eigen::Vector3d(origin_mm * 1e-3, 0.0, 0.0);
    table[i].divergence_h_rad = table[i].divergence_v_rad = divergence;
  }
  m.name = prod_line.empty() ? file.stem().string() : prod_line;
  m.beams = BeamTable(std::move(table));
  m.pattern.columns = columns;
  m.pattern.rate_hz = rate;
  m.lidar_to_sensor = mount;
  m.vendor_pixel_shift = shift;
  detail::finish(m, file);
  return m;
}

}  // namespace bml::sensors
