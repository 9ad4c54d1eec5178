// `bmlicap inspect sensor <name|calibration file> --out scan.png [--json beams.json]`: resolves a
// built-in sensor or a vendor calibration, scans the demo scene with it (rolling shutter, noise)
// and draws the destaggered range image and a top-down view; --json writes the beam table.
#include <algorithm>
#include <bml/core/error.hpp>
#include <bml/core/files.hpp>
#include <bml/core/image.hpp>
#include <bml/sensors/demo_scene.hpp>
#include <bml/sensors/range_image.hpp>
#include <bml/sensors/sensor_spec.hpp>
#include <bml/sensors/sweep.hpp>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "command.hpp"

namespace {

namespace bs = bml::sensors;

struct Options {
  std::string sensor;
  std::string out = "scan.png";
  std::string json;
  uint64_t seed = 0;
  bool clean = false;
  int slices = 64;
};

constexpr double kDeg = 180.0 / M_PI;

std::string beam_table_json(const bs::SensorModel& m) {
  nlohmann::json j;
  j["name"] = m.name;
  j["source"] = m.source;
  j["columns"] = m.pattern.columns;
  j["rate_hz"] = m.pattern.rate_hz;
  j["pattern"] = m.pattern.kind == bs::ScanPattern::Kind::Spinning ? "spinning" : "risley";
  j["azimuth_convention"] = "counter-clockwise about +Z, added to the head azimuth";
  j["min_range_m"] = m.min_range_m;
  j["max_range_m"] = m.max_range_m;
  j["range_quantum_m"] = m.range_quantum_m;
  nlohmann::json beams = nlohmann::json::array();
  for (const bs::Beam& b : m.beams) {
    beams.push_back({{"elevation_deg", b.elevation_rad * kDeg},
                     {"azimuth_offset_deg", b.azimuth_offset_rad * kDeg},
                     {"time_offset_s", b.time_offset_s},
                     {"ring", b.ring},
                     {"origin_mm", {b.origin_m.x() * 1e3, b.origin_m.y() * 1e3, b.origin_m.z() * 1e3}},
                     {"divergence_deg", {b.divergence_h_rad * kDeg, b.divergence_v_rad * kDeg}}});
  }
  j["beams"] = std::move(beams);
  return j.dump(2) + "\n";
}

// Range image (top) and top-down view coloured by semantic class (bottom).
void draw(const bs::SensorModel& m, const bs::PointFrame& f, const std::string& title,
          const std::string& path) {
  const bs::RangeImage img = bs::make_range_image(f, m, true);
  const int width = 1024;
  const int col_step = std::max(1, (img.cols + width - 1) / width);
  const int img_w = (img.cols + col_step - 1) / col_step;
  const int row_px = std::max(1, std::min(6, 256 / std::max(1, img.rows)));
  const int img_h = m.pattern.kind == bs::ScanPattern::Kind::Spinning ? img.rows * row_px : 256;
  const int top = 30, view = 640;
  bml::Canvas c(std::max(width, img_w) + 20, top + img_h + 40 + view + 20, {255, 255, 255});
  c.text(10, 20, title, {20, 20, 20}, 13);
  // Range image: nearer is warmer; black = no return. Risley patterns have no rows and
  // columns: their points are drawn by azimuth and elevation instead.
  const float max_r = 30.0f;
  auto range_color = [&](float range) { return bml::colormap(1.0 - std::min(range, max_r) / max_r); };
  if (m.pattern.kind == bs::ScanPattern::Kind::Spinning) {
    for (int r = 0; r < img.rows; ++r) {
      for (int x = 0; x < img_w; ++x) {
        float range = 0.0f;
        for (int k = 0; k < col_step && x * col_step + k < img.cols; ++k) {
          range = std::max(range, img.at(r, x * col_step + k));
        }
        c.rect(10 + x, top + r * row_px, 1, row_px, range > 0 ? range_color(range) : bml::Rgb{0, 0, 0}, true);
      }
    }
    c.text(10, top + img_h + 16, "destaggered range image (rows = rings top first, 0-30 m, black = none)",
           {60, 60, 60}, 11);
  } else {
    const bool pano = m.pattern.risley.panoramic;
    const double az_half = pano ? M_PI : 45.0 / kDeg, el_lo = pano ? -10.0 / kDeg : -45.0 / kDeg;
    const double el_hi = pano ? 55.0 / kDeg : 45.0 / kDeg;
    c.rect(10, top, width, img_h, {0, 0, 0}, true);
    for (size_t i = 0; i < f.size(); ++i) {
      const double az = std::atan2(f.y[i], f.x[i]), el = std::atan2(f.z[i], std::hypot(f.x[i], f.y[i]));
      const double px = 10 + (az_half - az) / (2 * az_half) * width;
      const double py = top + (el_hi - el) / (el_hi - el_lo) * img_h;
      c.rect(px, py, 2, 2, range_color(f.range[i]), true);
    }
    char label[160];
    std::snprintf(label, sizeof label,
                  "points by azimuth (%+.0f..%+.0f deg) and elevation (%+.0f..%+.0f deg), 0-30 m",
                  az_half * kDeg, -az_half * kDeg, el_hi * kDeg, el_lo * kDeg);
    c.text(10, top + img_h + 16, label, {60, 60, 60}, 11);
  }
  // Top-down: +X up the page, +Y to the left, 25 m radius.
  const double y0 = top + img_h + 30, scale = view / 50.0, cx = 10 + view / 2.0, cy = y0 + view / 2.0;
  c.rect(10, y0, view, view, {245, 245, 245}, true);
  for (size_t i = 0; i < f.size(); ++i) {
    const double px = cx - f.y[i] * scale, py = cy - f.x[i] * scale;
    if (px < 10 || px >= 10 + view || py < y0 || py >= y0 + view) continue;
    c.pixel(static_cast<int>(px), static_cast<int>(py), bml::label_color(f.semantic[i]));
  }
  c.circle(cx, cy, 4, {0, 0, 0}, true);
  c.text(20 + view, y0 + 20, "top-down, 50 m square, colour = class", {60, 60, 60}, 11);
  int line = 1;
  for (auto cls : {bs::SemanticClass::Human, bs::SemanticClass::Ground, bs::SemanticClass::StaticOccluder,
                   bs::SemanticClass::DynamicOccluder, bs::SemanticClass::Wall,
                   bs::SemanticClass::Pedestrian}) {
    const double ty = y0 + 20 + 18 * line++;
    c.rect(20 + view, ty - 9, 10, 10, bml::label_color(static_cast<int>(cls)), true);
    c.text(36 + view, ty, std::string(bs::semantic_class_name(cls)), {60, 60, 60}, 11);
  }
  c.write_png(path);
}

void run(const Options& o) {
  const bs::SensorModel m = bs::resolve_sensor(o.sensor);
  if (!o.json.empty()) bml::write_file_atomic(o.json, beam_table_json(m));

  // The demo scene, the figure walking across at 1.5 m/s, the sensor 1.2 m up.
  bs::RayCaster caster;
  bs::DemoScene scene = bs::build_demo_scene(caster, 24);
  const bs::WorldAtTime world = bs::walking_figure(scene, 1.5);
  const Eigen::Isometry3d mount(Eigen::Translation3d(0, 0, 1.2));
  const bs::SensorPoseAtTime pose = [&](double) { return mount; };
  const bs::FiringSchedule schedule(m);
  const bs::NoiseConfig cfg = o.clean ? bs::NoiseConfig::clean() : bs::NoiseConfig{};
  const bs::NoiseModel noise(cfg, m, o.seed);
  bs::Sweep sweep(schedule, &noise);
  bs::SweepOptions so;
  so.slices = o.slices;
  const bs::PointFrame& f = sweep.run(caster, world, pose, so);

  size_t human = 0;
  for (uint8_t s : f.semantic) human += s == static_cast<uint8_t>(bs::SemanticClass::Human);
  char title[256];
  std::snprintf(title, sizeof title, "%s: %zu beams x %d columns at %.0f Hz, %zu points (%zu on the figure)",
                m.name.c_str(), m.beams.size(), m.pattern.columns, m.pattern.rate_hz, f.size(), human);
  draw(m, f, title, o.out);
  std::printf("%s\nwrote %s\n", title, o.out.c_str());
  if (!o.json.empty()) std::printf("wrote %s\n", o.json.c_str());
}

void setup(CLI::App& inspect) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd =
      inspect.add_subcommand("sensor",
                             "Resolve a sensor (built-in name or Ouster .json / Velodyne .yaml / Hesai .csv "
                             "calibration), scan a test scene and draw the range image and a top-down view");
  cmd->add_option("sensor", o->sensor, "Built-in name (os1-128, vlp-16, avia, ...) or calibration file")
      ->required();
  cmd->add_option("-o,--out", o->out, "PNG to write");
  cmd->add_option("--json", o->json, "Also write the resolved beam table as JSON");
  cmd->add_option("--seed", o->seed, "Noise seed");
  cmd->add_option("--slices", o->slices, "Rolling-shutter time slices")->check(CLI::Range(1, 100000));
  cmd->add_flag("--clean", o->clean, "No noise");
  cmd->callback([o] { run(*o); });
}

BML_CLI_COMMAND("inspect", 40, setup);

}  // namespace
