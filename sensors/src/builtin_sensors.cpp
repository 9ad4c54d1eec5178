#include "bml/sensors/builtin_sensors.hpp"

#include <algorithm>
#include <bml/core/error.hpp>
#include <cctype>
#include <cmath>
#include <functional>
#include <map>

namespace bml::sensors {
namespace {

#include "builtin_tables.inc"

constexpr double kDeg = M_PI / 180.0;
// A Gaussian beam's full 1/e^2 angle from its FWHM.
constexpr double kFwhmToE2 = 1.699;

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

// Ouster mount: lidar frame 36.18 mm above the sensor frame, turned 180 deg about Z.
Eigen::Isometry3d ouster_lidar_to_sensor() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(0.0, 0.0, 0.03618);
  return t;
}

// Ouster OS0/OS1/OS2 with uniform elevations and the four-beam azimuth stagger.
SensorModel ouster(int family, int beams, int columns, double rate_hz) {
  struct Family {
    double half_fov_deg, stagger_deg[4], origin_mm, min_m, max_m, r10_m;
  };
  static const Family kFamilies[3] = {
      {45.0, {11.15, 3.68, -3.64, -10.81}, 27.67, 0.3, 50.0, 15.0},
      {21.2, {4.21, 1.41, -1.40, -4.22}, 15.806, 0.8, 120.0, 40.0},
      {11.25, {2.1, 0.7, -0.7, -2.1}, 13.762, 1.0, 240.0, 80.0},
  };
  const Family& f = kFamilies[family];
  std::vector<Beam> table(beams);
  for (int i = 0; i < beams; ++i) {
    Beam& b = table[i];
    b.elevation_rad = (f.half_fov_deg - 2.0 * f.half_fov_deg * i / (beams - 1)) * kDeg;
    // Ouster's beam_azimuth_angles are clockwise; ours are counter-clockwise.
    b.azimuth_offset_rad = -f.stagger_deg[i % 4] * kDeg;
    b.origin_m = Eigen::Vector3d(f.origin_mm * 1e-3, 0.0, 0.0);
    b.time_offset_s = 0.0;
  }
  SensorModel m;
  m.name = "os" + std::to_string(family) + "-" + std::to_string(beams) + "-" + std::to_string(columns) + "x" +
           std::to_string(static_cast<int>(rate_hz));
  m.beams = BeamTable(std::move(table));
  const double fwhm_deg = beams == 128 ? 0.18 : 0.13;
  m.beams.set_divergence(fwhm_deg * kFwhmToE2 * kDeg, fwhm_deg * kFwhmToE2 * kDeg);
  m.pattern.columns = columns;
  m.pattern.rate_hz = rate_hz;
  m.min_range_m = f.min_m;
  m.max_range_m = f.max_m;
  m.range_at_10pct_m = f.r10_m;
  m.range_quantum_m = 0.001;
  m.lidar_to_sensor = ouster_lidar_to_sensor();
  return m;
}

SensorModel spinning(std::string name, std::vector<Beam> beams, int columns, double rate_hz, double min_m,
                     double max_m, double r10_m, double quantum_m, double div_h_rad, double div_v_rad) {
  SensorModel m;
  m.name = std::move(name);
  m.beams = BeamTable(std::move(beams));
  m.beams.set_divergence(div_h_rad, div_v_rad);
  m.pattern.columns = columns;
  m.pattern.rate_hz = rate_hz;
  m.min_range_m = min_m;
  m.max_range_m = max_m;
  m.range_at_10pct_m = r10_m;
  m.range_quantum_m = quantum_m;
  return m;
}

// VLP-16: 2 deg steps interleaved by laser id; lasers 2.304 us apart in a 55.296 us cycle.
SensorModel vlp16() {
  static const double kVertOffsetMm[16] = {11.2, -0.7, 9.7, -2.2, 8.1, -3.7, 6.6, -5.1,
                                           5.1,  -6.6, 3.7, -8.1, 2.2, -9.7, 0.7, -11.2};
  std::vector<Beam> beams(16);
  for (int i = 0; i < 16; ++i) {
    beams[i].elevation_rad = (i % 2 == 0 ? -15.0 + i : 1.0 + (i - 1)) * kDeg;
    beams[i].origin_m = Eigen::Vector3d(0.0, 0.0, kVertOffsetMm[i] * 1e-3);
    beams[i].time_offset_s = i * 2.304e-6;
  }
  return spinning("vlp-16", std::move(beams), 1800, 10.0, 0.4, 100.0, 50.0, 0.002, 3.0e-3, 1.5e-3);
}

// VLP-32C (manual table; azimuth offsets [uncertain]); lasers fire in pairs 2.304 us apart.
SensorModel vlp32c() {
  static const double kElev[32] = {-25,    -1,    -1.667, -15.639, -11.31, 0,     -0.667, -8.843,
                                   -7.254, 0.333, -0.333, -6.148,  -5.333, 1.333, 0.667,  -4,
                                   -4.667, 1.667, 1,      -3.667,  -3.333, 3.333, 2.333,  -2.667,
                                   -3,     7,     4.667,  -2.333,  -2,     15,    10.333, -1.333};
  static const double kAz[32] = {1.4,  -4.2, 1.4,  -1.4, 1.4,  -1.4, 4.2,  -1.4, 1.4,  -4.2, 1.4,
                                 -1.4, 4.2,  -1.4, 4.2,  -1.4, 1.4,  -4.2, 1.4,  -4.2, 4.2,  -1.4,
                                 1.4,  -1.4, 1.4,  -1.4, 1.4,  -4.2, 4.2,  -1.4, 1.4,  -1.4};
  std::vector<Beam> beams(32);
  for (int i = 0; i < 32; ++i) {
    beams[i].elevation_rad = kElev[i] * kDeg;
    beams[i].azimuth_offset_rad = -kAz[i] * kDeg;
    beams[i].time_offset_s = (i / 2) * 2.304e-6;
  }
  return spinning("vlp-32c", std::move(beams), 1800, 10.0, 0.5, 200.0, 80.0, 0.004, 3.0e-3, 1.5e-3);
}

// HDL-32E: +10.67..-30.67 deg in 1.333 deg steps, interleaved; lasers 1.152 us apart.
SensorModel hdl32e() {
  std::vector<Beam> beams(32);
  for (int i = 0; i < 32; ++i) {
    const double base = i % 2 == 0 ? -30.67 : -9.33;
    beams[i].elevation_rad = (base + 1.333 * (i / 2)) * kDeg;
    beams[i].time_offset_s = i * 1.152e-6;
  }
  return spinning("hdl-32e", std::move(beams), 2170, 10.0, 1.0, 100.0, 50.0, 0.002, 2.79e-3, 2.79e-3);
}

// HDL-64E S3 (xiesc unit, sorted): upper block lasers 0..31, lower 32..63; the blocks fire
// together, 1.5 us apart within the cycle [uncertain].
SensorModel hdl64e() {
  static const double kElev[64] = {
      1.96,    1.562,   1.293,   0.895,   0.591,   0.204,   -0.089,  -0.452,  -0.756,  -1.143,  -1.459,
      -1.81,   -2.091,  -2.488,  -2.792,  -3.119,  -3.469,  -3.819,  -4.157,  -4.53,   -4.809,  -5.135,
      -5.483,  -5.889,  -6.19,   -6.56,   -6.849,  -7.23,   -7.552,  -7.943,  -8.219,  -8.563,  -8.775,
      -9.3,    -9.744,  -10.176, -10.754, -11.295, -11.913, -12.294, -12.83,  -13.163, -13.806, -14.291,
      -14.927, -15.385, -15.906, -16.274, -16.801, -17.368, -17.964, -18.429, -18.923, -19.247, -19.892,
      -20.429, -21.064, -21.491, -21.976, -22.358, -22.966, -23.549, -24.147, -24.555};
  std::vector<Beam> beams(64);
  for (int i = 0; i < 64; ++i) {
    beams[i].elevation_rad = kElev[i] * kDeg;
    beams[i].time_offset_s = (i % 32) * 1.5e-6;
  }
  return spinning("hdl-64e", std::move(beams), 2083, 10.0, 0.9, 120.0, 50.0, 0.002, 3.4e-3, 3.4e-3);
}

// VLS-128 from the driver's table; 16 firing groups of 8 lasers in a 53.3 us cycle [derived].
SensorModel vls128() {
  std::vector<Beam> beams(128);
  for (int i = 0; i < 128; ++i) {
    beams[i].elevation_rad = kVls128[i][0] * kDeg;
    // Velodyne's rot_correction is subtracted from a clockwise azimuth: +ccw.
    beams[i].azimuth_offset_rad = kVls128[i][1] * kDeg;
    beams[i].time_offset_s = (i / 8) * 53.3e-6 / 16.0;
  }
  return spinning("vls-128", std::move(beams), 1876, 10.0, 0.5, 245.0, 100.0, 0.004, 3.0e-3, 1.5e-3);
}

// Hesai tables (azimuth clockwise in the file); per-channel firing offsets unpublished: 0.
template <size_t N>
SensorModel hesai(std::string name, const double (&table)[N][2], double max_m, double r10_m) {
  std::vector<Beam> beams(N);
  for (size_t i = 0; i < N; ++i) {
    beams[i].elevation_rad = table[i][0] * kDeg;
    beams[i].azimuth_offset_rad = -table[i][1] * kDeg;
  }
  return spinning(std::move(name), std::move(beams), 1800, 10.0, 0.3, max_m, r10_m, 0.004, 3.0e-3, 1.5e-3);
}

// A Risley-prism sensor at 10 Hz: `emitters` beams stacked `spacing_deg` apart in elevation,
// `firings` per frame, ranges in metres (range_max, range at 10 % reflectivity, 2 mm quantum).
SensorModel risley_sensor(std::string name, int emitters, double spacing_deg, double div_h_deg,
                          double div_v_deg, int firings, double min_m, double max_m, double r10_m) {
  std::vector<Beam> beams(static_cast<size_t>(emitters));
  for (int i = 0; i < emitters; ++i) beams[i].elevation_rad = (i - 0.5 * (emitters - 1)) * spacing_deg * kDeg;
  SensorModel m;
  m.name = std::move(name);
  m.beams = BeamTable(std::move(beams));
  m.beams.set_divergence(div_h_deg * kDeg, div_v_deg * kDeg);
  m.pattern.kind = ScanPattern::Kind::Risley;
  m.pattern.columns = firings;
  m.pattern.rate_hz = 10.0;
  m.min_range_m = min_m;
  m.max_range_m = max_m;
  m.range_at_10pct_m = r10_m;
  m.range_quantum_m = 0.002;
  return m;
}

// Livox Avia: three Risley prisms (HELIOS rotor rates), six emitters, 4000 firings per frame
// at 10 Hz (240 k pts/s); deflections chosen to fill the 70.4 x 77.2 deg FOV [assumed].
SensorModel livox_avia() {
  SensorModel m = risley_sensor("avia", 6, 0.3, 0.03, 0.28, 4000, 1.0, 450.0, 190.0);
  m.pattern.risley.prisms = {
      {-131.5463, 17.0 * kDeg, 0.0}, {40.8032, 13.0 * kDeg, 0.7}, {213.1611, 8.0 * kDeg, 1.9}};
  return m;
}

// Livox Mid-360: a 10 Hz spinning head whose elevation oscillates between -7 and +52 deg by
// two incommensurate prisms; four emitters, 5000 firings per frame (200 k pts/s) [assumed].
SensorModel livox_mid360() {
  SensorModel m = risley_sensor("mid-360", 4, 0.5, 0.1, 0.3, 5000, 0.1, 70.0, 40.0);
  m.pattern.risley.panoramic = true;
  m.pattern.risley.centre_elevation_rad = 22.5 * kDeg;
  m.pattern.risley.prisms = {{-10.0, 0.0, 0.0}, {131.5463, 18.0 * kDeg, 0.0}, {-40.8032, 11.5 * kDeg, 1.1}};
  return m;
}

const std::map<std::string, std::function<SensorModel()>>& fixed_models() {
  static const std::map<std::string, std::function<SensorModel()>> kModels = {
      {"vlp-16", vlp16},
      {"vlp-32c", vlp32c},
      {"hdl-32e", hdl32e},
      {"hdl-64e", hdl64e},
      {"vls-128", vls128},
      {"pandar64", [] { return hesai("pandar64", kPandar64, 200.0, 60.0); }},
      {"pandar128", [] { return hesai("pandar128", kPandar128, 200.0, 60.0); }},
      {"avia", livox_avia},
      {"mid-360", livox_mid360},
  };
  return kModels;
}

// Parses "os<f>-<beams>[-<cols>x<hz>]"; false when the name is not an Ouster name.
bool parse_ouster(const std::string& name, int& family, int& beams, int& columns, int& rate) {
  columns = 1024;
  rate = 10;
  char tail = 0;
  int n = std::sscanf(name.c_str(), "os%d-%d-%dx%d%c", &family, &beams, &columns, &rate, &tail);
  if (n == 4) return true;
  columns = 1024;
  rate = 10;
  n = std::sscanf(name.c_str(), "os%d-%d%c", &family, &beams, &tail);
  return n == 2;
}

}  // namespace

std::vector<std::string> builtin_sensor_names() {
  std::vector<std::string> names;
  for (int f = 0; f <= 2; ++f) {
    for (int b : {32, 64, 128}) names.push_back("os" + std::to_string(f) + "-" + std::to_string(b));
  }
  for (const auto& [name, make] : fixed_models()) names.push_back(name);
  return names;
}

bool is_builtin_sensor(std::string_view name) {
  const std::string n = lower(name);
  int f, b, c, r;
  return fixed_models().count(n) > 0 || parse_ouster(n, f, b, c, r);
}

SensorModel builtin_sensor(std::string_view name) {
  const std::string n = lower(name);
  if (auto it = fixed_models().find(n); it != fixed_models().end()) return it->second();
  int family = 0, beams = 0, columns = 0, rate = 0;
  if (parse_ouster(n, family, beams, columns, rate)) {
    const bool mode_ok = (columns == 512 || columns == 1024 || columns == 2048) &&
                         (rate == 10 || (rate == 20 && columns <= 1024));
    if (family < 0 || family > 2 || (beams != 32 && beams != 64 && beams != 128) || !mode_ok) {
      throw InputError("sensor '" + std::string(name) +
                       "': Ouster models are os0/os1/os2 with 32, 64 or 128 beams and modes "
                       "512x10, 512x20, 1024x10, 1024x20, 2048x10");
    }
    return ouster(family, beams, columns, rate);
  }
  std::string known;
  for (const auto& k : builtin_sensor_names()) known += (known.empty() ? "" : ", ") + k;
  throw InputError("sensor '" + std::string(name) + "': unknown built-in sensor (known: " + known +
                   ", or a calibration file .json/.yaml/.csv)");
}

}  // namespace bml::sensors
