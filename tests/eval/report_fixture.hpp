#pragma once
// A small synthetic sweep result directory for the report tests: 3 models, 3 occlusion levels,
// 2 drop rates (one cell missing, one metric null) and one viewer file whose points and joints
// sit at known places: a T-posed subject 5 m in front of the sensor, ground, a wall beside it.
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace bml::test::report {

using json = nlohmann::ordered_json;

inline const std::vector<std::string> kModels{"bmlicap-tiny", "lidarcap", "mean-pose"};
inline const std::vector<double> kLevels{0.0, 0.4, 0.8};
inline const std::vector<double> kRates{0.0, 0.5};
inline const char* const kViewerFile = "viewer/occ0.40_drop0.50_seq_0000.json";
// The title and a label name try to end the page's <script> elements.
inline const char* const kViewerTitle = "occlusion 0.4, drop 0.5, seq_0000 </script><b>";
inline const char* const kHostileLabel = "</script><script>alert(1)</script>";

// The cell the sweep leaves out, and the row whose jitter is null.
inline bool missing_cell(size_t m, size_t l, size_t r) {
  return m == 2 && l == 2 && r == 1;
}
inline bool null_jitter(size_t m, size_t l, size_t r) {
  return m == 0 && l == 1 && r == 1;
}

inline double mpjpe(size_t m, size_t l, size_t r) {
  return 50.5 + 100 * kLevels[l] + 20 * kRates[r] + 10 * static_cast<double>(m);
}
inline double accel(size_t m, size_t l, size_t r) {
  return 5.2 + 10 * kLevels[l] + 4 * kRates[r] + static_cast<double>(m);
}

inline json results_json() {
  json j;
  j["format"] = 1;
  j["models"] = kModels;
  j["occlusion_levels"] = kLevels;
  j["drop_rates"] = kRates;
  j["metrics"] = {{"mpjpe_mm", "MPJPE (mm)"},
                  {"pa_mpjpe_mm", "PA-MPJPE (mm)"},
                  {"pck_0.5", "PCK@0.5"},
                  {"accel_mm_frame2", "accel error (mm/frame^2)"},
                  {"accel_m_s2", "accel error (m/s^2)"},
                  {"jitter", "jitter"}};
  j["rows"] = json::array();
  for (size_t m = 0; m < kModels.size(); ++m)
    for (size_t r = 0; r < kRates.size(); ++r)
      for (size_t l = 0; l < kLevels.size(); ++l) {
        if (missing_cell(m, l, r)) continue;
        json row;
        row["model"] = kModels[m];
        row["occlusion_target"] = kLevels[l];
        row["occlusion_measured"] = std::min(1.0, kLevels[l] + 0.013);
        row["drop_rate"] = kRates[r];
        row["sequences"] = 2;
        row["frames"] = 60;
        row["metrics"] = {
            {"mpjpe_mm", mpjpe(m, l, r)},
            {"pa_mpjpe_mm", 0.75 * mpjpe(m, l, r)},
            {"pck_0.5", 0.95 - 0.5 * kLevels[l] - 0.02 * static_cast<double>(m)},
            {"accel_mm_frame2", accel(m, l, r)},
            {"accel_m_s2", accel(m, l, r) * 0.1},
            {"jitter", null_jitter(m, l, r) ? json(nullptr) : json(20.5 + static_cast<double>(m))}};
        j["rows"].push_back(row);
      }
  j["viewer"] = json::array({{{"title", kViewerTitle}, {"file", kViewerFile}}});
  return j;
}

inline const std::vector<int> kParents{-1, 0, 0, 0,  1,  2,  3,  4,  5,  6,  7,  8,
                                       9,  9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21};

// SMPL's 24 joints in a T-pose, world frame (Z up, metres), pelvis at `pelvis`.
inline std::vector<double> t_pose(std::array<double, 3> pelvis) {
  static const double offsets[24][3] = {
      {0, 0, 0},           {0, 0.09, -0.08},     {0, -0.09, -0.08}, {0, 0, 0.12},      {0, 0.10, -0.48},
      {0, -0.10, -0.48},   {0, 0, 0.25},         {0, 0.10, -0.88},  {0, -0.10, -0.88}, {0, 0, 0.32},
      {0.12, 0.10, -0.93}, {0.12, -0.10, -0.93}, {0, 0, 0.55},      {0, 0.08, 0.48},   {0, -0.08, 0.48},
      {0, 0, 0.70},        {0, 0.18, 0.48},      {0, -0.18, 0.48},  {0, 0.43, 0.48},   {0, -0.43, 0.48},
      {0, 0.66, 0.48},     {0, -0.66, 0.48},     {0, 0.74, 0.48},   {0, -0.74, 0.48}};
  std::vector<double> out;
  for (const auto& o : offsets)
    for (int k = 0; k < 3; ++k) out.push_back(pelvis[static_cast<size_t>(k)] + o[k]);
  return out;
}

inline std::vector<double> shifted(std::vector<double> joints, double dx, double dy, double dz) {
  for (size_t i = 0; i + 2 < joints.size(); i += 3) {
    joints[i] += dx;
    joints[i + 1] += dy;
    joints[i + 2] += dz;
  }
  return joints;
}

// Five frames at 10 fps; frame 2 is dropped (no points, no predictions), lidarcap has no
// prediction in frame 1, the dynamic occluder (label 4) shows only in frame 3.
inline json viewer_json() {
  json j;
  j["fps"] = 10;
  j["parents"] = kParents;
  j["label_names"] = {{"0", "none"},
                      {"1", "human"},
                      {"2", "ground"},
                      {"3", "static occluder"},
                      {"4", "dynamic occluder"},
                      {"5", kHostileLabel}};
  j["models"] = {"bmlicap-tiny", "lidarcap"};
  j["frames"] = json::array();
  for (int f = 0; f < 5; ++f) {
    const std::vector<double> gt = t_pose({5.0 + 0.05 * f, 0.0, 0.95});
    std::vector<double> points;
    std::vector<int> labels;
    auto add = [&](double x, double y, double z, int label) {
      points.insert(points.end(), {x, y, z});
      labels.push_back(label);
    };
    const bool dropped = f == 2;
    if (!dropped) {
      // Human: samples along every bone, a little towards the sensor.
      for (size_t k = 1; k < kParents.size(); ++k) {
        const size_t p = static_cast<size_t>(kParents[k]);
        for (int s = 0; s <= 4; ++s) {
          const double t = s / 4.0;
          add(gt[3 * p] + t * (gt[3 * k] - gt[3 * p]) - 0.08,
              gt[3 * p + 1] + t * (gt[3 * k + 1] - gt[3 * p + 1]),
              gt[3 * p + 2] + t * (gt[3 * k + 2] - gt[3 * p + 2]), 1);
        }
      }
      // Ground under the subject and a wall to its right.
      for (double x = 3.5; x <= 7.0 + 1e-9; x += 0.25)
        for (double y = -1.5; y <= 1.5 + 1e-9; y += 0.25) add(x, y, 0.0, 2);
      for (double y = -1.6; y <= -1.0 + 1e-9; y += 0.04)
        for (double z = 0.0; z <= 1.0 + 1e-9; z += 0.04) add(4.6, y, z, 3);
      if (f == 3)
        for (double z = 0.0; z <= 1.5; z += 0.05) add(4.2, 0.3, z, 4);
    }
    json pred = json::object();
    if (!dropped) pred["bmlicap-tiny"] = shifted(gt, 0.0, 0.0, 0.35);
    if (!dropped && f != 1) pred["lidarcap"] = shifted(gt, 0.0, 0.0, -0.35);
    j["frames"].push_back({{"t", 0.1 * f},
                           {"dropped", dropped},
                           {"points", points},
                           {"labels", labels},
                           {"gt", gt},
                           {"pred", pred}});
  }
  return j;
}

inline void write_text(const std::filesystem::path& file, const std::string& text) {
  std::filesystem::create_directories(file.parent_path());
  std::ofstream(file, std::ios::binary) << text;
}

// Writes the sweep directory: results.json and the viewer file.
inline void write_sweep(const std::filesystem::path& dir, const json& results, const json& viewer) {
  write_text(dir / "results.json", results.dump(1));
  write_text(dir / kViewerFile, viewer.dump());
}

}  // namespace bml::test::report
