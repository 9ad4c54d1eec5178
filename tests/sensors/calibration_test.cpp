#include "bml/sensors/calibration.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <bml/core/error.hpp>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bml/testsupport/shared_data.hpp"

namespace bml::sensors {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = M_PI / 180.0;

std::vector<fs::path> files_in(const fs::path& dir, const std::string& ext) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ext) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The error of loading `file`, or "" when it loads.
std::string load_error(const fs::path& file) {
  try {
    load_calibration(file);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

void expect_one_line_naming(const std::string& error, const fs::path& file) {
  EXPECT_FALSE(error.empty()) << file << " was accepted";
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  EXPECT_EQ(error.rfind(file.string(), 0), 0u) << error;
  EXPECT_GT(error.size(), file.string().size() + 4) << error;
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

TEST(OusterMetadata, EveryFileLoadsWithTheFilesAngles) {
  BML_REQUIRE_SHARED(dir, "sensors/ouster");
  const auto files = files_in(dir, ".json");
  ASSERT_EQ(files.size(), 4u);
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    const SensorModel m = load_calibration(f);
    std::ifstream in(f);
    const nlohmann::json j = nlohmann::json::parse(in);
    const nlohmann::json& bi = j.contains("beam_intrinsics") ? j["beam_intrinsics"] : j;
    const auto alt = bi["beam_altitude_angles"].get<std::vector<double>>();
    const auto az = bi["beam_azimuth_angles"].get<std::vector<double>>();
    ASSERT_EQ(m.beams.size(), alt.size());
    for (size_t i = 0; i < alt.size(); ++i) {
      EXPECT_NEAR(m.beams[i].elevation_rad, alt[i] * kDeg, 1e-12);
      EXPECT_NEAR(m.beams[i].azimuth_offset_rad, -az[i] * kDeg, 1e-12);
    }
    const std::string mode = j.contains("config_params") ? j["config_params"]["lidar_mode"].get<std::string>()
                                                         : j["lidar_mode"].get<std::string>();
    EXPECT_EQ(std::to_string(m.pattern.columns) + "x" + std::to_string(static_cast<int>(m.pattern.rate_hz)),
              mode);
    if (bi.contains("lidar_origin_to_beam_origin_mm")) {
      EXPECT_NEAR(m.beams[0].origin_m.x(), bi["lidar_origin_to_beam_origin_mm"].get<double>() * 1e-3, 1e-12);
    }
    // Ouster's own mount: 36.18 mm up, turned 180 deg.
    EXPECT_NEAR(m.lidar_to_sensor.translation().z(), 0.03618, 1e-9);
    EXPECT_NEAR(m.lidar_to_sensor.linear()(0, 0), -1.0, 1e-12);
  }
}

TEST(OusterMetadata, BeamCountsOfTheKnownUnits) {
  BML_REQUIRE_SHARED(dir, "sensors/ouster");
  EXPECT_EQ(load_calibration(dir / "1_12_os1-991937000062-16A0_legacy.json").beams.size(), 64u);
  EXPECT_EQ(load_calibration(dir / "1_14_6cccd_os-882002000138-128_legacy.json").beams.size(), 128u);
  EXPECT_EQ(load_calibration(dir / "2_0_0_os1-991913000010-64.json").beams.size(), 64u);
  const SensorModel m = load_calibration(dir / "2_3_1_os-992146000760-128.json");
  EXPECT_EQ(m.beams.size(), 128u);
  EXPECT_EQ(m.name, "OS-1-128");
  EXPECT_NEAR(m.beams[0].elevation_rad, 21.34 * kDeg, 1e-12);
  EXPECT_NEAR(m.beams[127].elevation_rad, -21.62 * kDeg, 1e-9);
}

TEST(OusterMetadata, DestaggerShiftFromAnglesMatchesTheVendorsPixelShift) {
  BML_REQUIRE_SHARED(dir, "sensors/ouster");
  int checked = 0;
  // OS1 units; the OS0 file's vendor shift is nominal (48/32/16/0) while its angles vary.
  for (const char* name : {"2_0_0_os1-991913000010-64.json", "2_3_1_os-992146000760-128.json"}) {
    const SensorModel m = load_calibration(dir / name);
    ASSERT_FALSE(m.vendor_pixel_shift.empty());
    SCOPED_TRACE(name);
    const std::vector<int> ours = m.angle_destagger_shift();
    const int lo = *std::min_element(m.vendor_pixel_shift.begin(), m.vendor_pixel_shift.end());
    for (size_t i = 0; i < ours.size(); ++i) EXPECT_EQ(ours[i], m.vendor_pixel_shift[i] - lo) << "beam " << i;
    ++checked;
  }
  EXPECT_EQ(checked, 2);
  // Where the file gives a shift, destaggering uses it.
  const SensorModel os0 = load_calibration(dir / "1_14_6cccd_os-882002000138-128_legacy.json");
  EXPECT_EQ(os0.destagger_shift()[0], 48);
  EXPECT_EQ(os0.destagger_shift()[3], 0);
}

TEST(OusterMetadata, EveryMalformedFileIsRefusedWithOneLine) {
  BML_REQUIRE_SHARED(dir, "sensors/ouster/malformed");
  const auto files = files_in(dir, ".json");
  ASSERT_EQ(files.size(), 8u);
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    const std::string error = load_error(f);
    expect_one_line_naming(error, f);
  }
  // The reasons are the ones each file was made for.
  auto reason = [&](const char* name) { return load_error(dir / name); };
  EXPECT_NE(reason("complete_but_all_zeros_legacy.json").find("all zero"), std::string::npos);
  EXPECT_NE(reason("garbled_legacy_and_nonlegacy.json").find("garbled"), std::string::npos);
  EXPECT_NE(reason("incomplete_data_format_legacy.json").find("data_format.columns_per_frame: missing"),
            std::string::npos);
  EXPECT_NE(
      reason("incomplete_data_format_nonlegacy.json").find("lidar_data_format.pixels_per_column: missing"),
      std::string::npos);
  EXPECT_NE(reason("incomplete_no_calref_nonlegacy.json").find("calibration_status: missing"),
            std::string::npos);
  EXPECT_NE(reason("incomplete_no_sensor_info_nonlegacy.json").find("sensor_info: missing"),
            std::string::npos);
  EXPECT_NE(
      reason("incorrect_nbeam_angles_legacy_113.json").find("64 angles but beam_altitude_angles has 63"),
      std::string::npos);
  EXPECT_NE(reason("legacy_with_calibration_status.json").find("calibration_status"), std::string::npos);
}

TEST(OusterMetadata, BrokenJsonAndWrongTypesAreRefused) {
  const fs::path dir = test::scratch_dir();
  BML_REQUIRE_SHARED(good, "sensors/ouster/2_3_1_os-992146000760-128.json");
  std::ifstream in(good);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  // Every truncation of a good file is refused, none crashes.
  for (size_t cut = 0; cut < text.size(); cut += 97) {
    write(dir / "cut.json", text.substr(0, cut));
    expect_one_line_naming(load_error(dir / "cut.json"), dir / "cut.json");
  }
  nlohmann::json j = nlohmann::json::parse(text);
  j["beam_intrinsics"]["beam_altitude_angles"][3] = "high";
  write(dir / "type.json", j.dump());
  EXPECT_NE(load_error(dir / "type.json").find("beam_intrinsics.beam_altitude_angles[3]: expected a number"),
            std::string::npos);
  j = nlohmann::json::parse(text);
  j["config_params"]["lidar_mode"] = "1000x7";
  write(dir / "mode.json", j.dump());
  EXPECT_NE(load_error(dir / "mode.json").find("config_params.lidar_mode"), std::string::npos);
  write(dir / "array.json", "[1, 2, 3]");
  expect_one_line_naming(load_error(dir / "array.json"), dir / "array.json");
  write(dir / "deep.json", std::string(100000, '['));
  expect_one_line_naming(load_error(dir / "deep.json"), dir / "deep.json");
  // A number beyond double range is nlohmann's out_of_range, found by fuzzing.
  write(dir / "overflow.json", "{\"beam_altitude_angles\": [1e999]}");
  expect_one_line_naming(load_error(dir / "overflow.json"), dir / "overflow.json");
  EXPECT_NE(load_error(dir / "missing.json").find("no such file"), std::string::npos);
}

TEST(VelodyneCalibration, EveryFileLoadsWithTheFilesAngles) {
  BML_REQUIRE_SHARED(dir, "sensors/velodyne");
  const auto files = files_in(dir, ".yaml");
  ASSERT_EQ(files.size(), 5u);
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    const SensorModel m = load_calibration(f);
    const YAML::Node root = YAML::LoadFile(f.string());
    const YAML::Node lasers = root["lasers"];
    ASSERT_EQ(m.beams.size(), lasers.size());
    EXPECT_EQ(static_cast<int>(m.beams.size()), root["num_lasers"].as<int>());
    for (size_t i = 0; i < lasers.size(); ++i) {
      EXPECT_NEAR(m.beams[i].elevation_rad, lasers[i]["vert_correction"].as<double>(), 1e-12);
      EXPECT_NEAR(m.beams[i].azimuth_offset_rad, lasers[i]["rot_correction"].as<double>(), 1e-12);
      const double v_off =
          lasers[i]["vert_offset_correction"] ? lasers[i]["vert_offset_correction"].as<double>() : 0.0;
      EXPECT_NEAR(m.beams[i].origin_m.z(), v_off, 1e-12);
    }
    EXPECT_NEAR(m.range_quantum_m, root["distance_resolution"].as<double>(), 1e-12);
  }
}

TEST(VelodyneCalibration, Vlp16FileMatchesTheBuiltinTable) {
  BML_REQUIRE_SHARED(f, "sensors/velodyne/VLP16db.yaml");
  const SensorModel m = load_calibration(f);
  const double expected[16] = {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15};
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(m.beams[i].elevation_rad, expected[i] * kDeg, 1e-9);
  EXPECT_NEAR(m.beams[5].time_offset_s, 5 * 2.304e-6, 1e-15);
}

TEST(VelodyneCalibration, BadFilesAreRefusedWithTheirLine) {
  const fs::path dir = test::scratch_dir();
  const std::string laser = "  - {laser_id: 0, rot_correction: 0.0, vert_correction: 0.1}\n";
  write(dir / "count.yaml", "num_lasers: 2\nlasers:\n" + laser);
  EXPECT_NE(load_error(dir / "count.yaml").find("num_lasers is 2 but 'lasers' lists 1"), std::string::npos);
  write(dir / "deg.yaml", "lasers:\n  - {laser_id: 0, rot_correction: 0.0, vert_correction: 15.0}\n");
  const std::string deg = load_error(dir / "deg.yaml");
  EXPECT_NE(deg.find("deg.yaml:2:"), std::string::npos) << deg;
  EXPECT_NE(deg.find("degrees given?"), std::string::npos) << deg;
  // A laser_id beyond int range is refused before any cast (found by fuzzing).
  write(dir / "huge.yaml", "lasers:\n  - {laser_id: 1e30, rot_correction: 0.0, vert_correction: 0.1}\n");
  EXPECT_NE(load_error(dir / "huge.yaml").find("laser_id must be an integer"), std::string::npos);
  write(dir / "dup.yaml", "lasers:\n" + laser + laser);
  EXPECT_NE(load_error(dir / "dup.yaml").find("laser_id"), std::string::npos);
  write(dir / "syntax.yaml", "lasers: [ {laser_id: 0\n");
  expect_one_line_naming(load_error(dir / "syntax.yaml"), dir / "syntax.yaml");
  write(dir / "nolasers.yaml", "num_lasers: 16\n");
  EXPECT_NE(load_error(dir / "nolasers.yaml").find("missing 'lasers'"), std::string::npos);
  write(dir / "missing.yaml", "lasers:\n  - {laser_id: 0, rot_correction: 0.0}\n");
  EXPECT_NE(load_error(dir / "missing.yaml").find("missing 'vert_correction'"), std::string::npos);
  write(dir / "text.yaml", "lasers:\n  - {laser_id: 0, rot_correction: abc, vert_correction: 0.1}\n");
  EXPECT_NE(load_error(dir / "text.yaml").find("'rot_correction' must be a finite number"),
            std::string::npos);
}

TEST(HesaiCalibration, EveryFileLoadsWithTheFilesAngles) {
  BML_REQUIRE_SHARED(dir, "sensors/hesai");
  const auto files = files_in(dir, ".csv");
  ASSERT_EQ(files.size(), 4u);
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    const SensorModel m = load_calibration(f);
    std::ifstream in(f);
    std::string line;
    std::getline(in, line);  // header
    size_t n = 0;
    while (std::getline(in, line)) {
      if (line.find_first_not_of(" \r\t") == std::string::npos) continue;
      double id = 0, el = 0, az = 0;
      ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf", &id, &el, &az), 3) << line;
      ASSERT_LT(n, m.beams.size());
      EXPECT_NEAR(m.beams[n].elevation_rad, el * kDeg, 1e-12);
      EXPECT_NEAR(m.beams[n].azimuth_offset_rad, -az * kDeg, 1e-12);
      ++n;
    }
    EXPECT_EQ(m.beams.size(), n);
  }
  EXPECT_EQ(load_calibration(dir / "Pandar64.csv").beams.size(), 64u);
  EXPECT_EQ(load_calibration(dir / "Pandar128E4X.csv").beams.size(), 128u);
  EXPECT_EQ(load_calibration(dir / "PandarXT32.csv").beams.size(), 32u);
  EXPECT_EQ(load_calibration(dir / "PandarQT64.csv").beams.size(), 64u);
}

TEST(HesaiCalibration, BadRowsAreRefusedWithTheirLine) {
  const fs::path dir = test::scratch_dir();
  write(dir / "short.csv", "Laser id,Elevation,Azimuth\n1,2.0,0.1\n2,3.0\n");
  EXPECT_NE(load_error(dir / "short.csv").find("short.csv:3: expected 'id, elevation, azimuth'"),
            std::string::npos);
  write(dir / "text.csv", "Laser id,Elevation,Azimuth\n1,up,0.1\n");
  EXPECT_NE(load_error(dir / "text.csv").find("text.csv:2: elevation"), std::string::npos);
  write(dir / "dup.csv", "Laser id,Elevation,Azimuth\n1,2.0,0.1\n1,3.0,0.1\n");
  EXPECT_NE(load_error(dir / "dup.csv").find("duplicate channel id"), std::string::npos);
  write(dir / "empty.csv", "Laser id,Elevation,Azimuth\n");
  EXPECT_NE(load_error(dir / "empty.csv").find("no channels"), std::string::npos);
  write(dir / "bin.csv", std::string("\x00\x01\x02,\xff\xfe\n", 8));
  expect_one_line_naming(load_error(dir / "bin.csv"), dir / "bin.csv");
  write(dir / "x.txt", "1,2,3\n");
  EXPECT_NE(load_error(dir / "x.txt").find("unknown calibration type"), std::string::npos);
}

}  // namespace
}  // namespace bml::sensors
