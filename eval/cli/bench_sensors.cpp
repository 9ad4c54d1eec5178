// `bmlicap bench sensors`: ray casting and rolling-shutter sweeps on the demo scene (one
// ~10k-triangle figure, >= 20 occluders, walls, ground) with an OS1-128 x 1024 sensor.
// References measured in the same run: single-ray casting, MuJoCo's mj_ray on the same scene
// as primitives, and a one-slice static sweep.
#include <mujoco/mujoco.h>

#include <algorithm>
#include <bml/core/bench.hpp>
#include <bml/sensors/builtin_sensors.hpp>
#include <bml/sensors/demo_scene.hpp>
#include <bml/sensors/sweep.hpp>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <sstream>

#include "command.hpp"

namespace {

namespace bs = bml::sensors;

// One OS1-128 x 1024 frame as world rays from 1.2 m above the ground, in the packet order the
// sweep casts in.
bs::RayBatch world_rays(const bs::SensorModel& m) {
  const bs::FiringSchedule schedule(m);
  const bs::RayBatch& grid = schedule.rays();
  bs::PacketLayout layout;
  bs::packet_layout(schedule.columns(), schedule.beams(), 1, layout);
  bs::RayBatch r;
  r.resize(grid.size());
  for (size_t i = 0; i < grid.size(); ++i) {
    const size_t j = layout.position[i];
    r.ox[j] = grid.ox[i];
    r.oy[j] = grid.oy[i];
    r.oz[j] = grid.oz[i] + 1.2f;
    r.dx[j] = grid.dx[i];
    r.dy[j] = grid.dy[i];
    r.dz[j] = grid.dz[i];
    r.t[j] = grid.t[i];
    r.beam[j] = grid.beam[i];
    r.column[j] = grid.column[i];
  }
  return r;
}

// The demo scene as MuJoCo primitives: plane, boxes and the figure's ellipsoids.
std::string scene_mjcf(const bs::DemoScene& s) {
  std::ostringstream x;
  x << "<mujoco><worldbody><geom type='plane' size='100 100 1'/>";
  auto box = [&](const Eigen::Vector3f& c, const Eigen::Vector3f& h) {
    x << "<geom type='box' pos='" << c.x() << ' ' << c.y() << ' ' << c.z() << "' size='" << h.x() << ' '
      << h.y() << ' ' << h.z() << "'/>";
  };
  box({25.0f, 0.0f, 2.0f}, {0.2f, 25.0f, 2.0f});
  box({-25.0f, 0.0f, 2.0f}, {0.2f, 25.0f, 2.0f});
  box({0.0f, 25.0f, 2.0f}, {25.0f, 0.2f, 2.0f});
  box({0.0f, -25.0f, 2.0f}, {25.0f, 0.2f, 2.0f});
  for (const auto& [c, h] : s.boxes) box(c, h);
  for (const auto& p : s.body.parts) {
    const Eigen::Vector3f c = p.centre + s.body.position;
    x << "<geom type='ellipsoid' pos='" << c.x() << ' ' << c.y() << ' ' << c.z() << "' size='" << p.radii.x()
      << ' ' << p.radii.y() << ' ' << p.radii.z() << "'/>";
  }
  x << "</worldbody></mujoco>";
  return x.str();
}

struct MjScene {
  mjModel* model = nullptr;
  mjData* data = nullptr;
  explicit MjScene(const std::string& xml) {
    char error[1000] = "";
    mjVFS vfs;
    mj_defaultVFS(&vfs);
    mj_makeEmptyFileVFS(&vfs, "scene.xml", static_cast<int>(xml.size()));
    const int f = mj_findFileVFS(&vfs, "scene.xml");
    std::memcpy(vfs.filedata[f], xml.data(), xml.size());
    model = mj_loadXML("scene.xml", &vfs, error, sizeof error);
    mj_deleteVFS(&vfs);
    if (!model) throw bml::RuntimeError(std::string("bench sensors: MuJoCo scene: ") + error);
    data = mj_makeData(model);
    mj_forward(model, data);
  }
  ~MjScene() {
    mj_deleteData(data);
    mj_deleteModel(model);
  }
};

// Median seconds per call of a and b, timed alternately so both see the same machine load.
std::pair<double, double> alternate(const std::string& name, const std::function<void()>& a,
                                    const std::function<void()>& b, int rounds = 5) {
  std::vector<double> ta, tb;
  for (int r = 0; r < rounds; ++r) {
    ta.push_back(bml::bench::seconds_per_call(name + " (a)", a, 0.05, 1));
    tb.push_back(bml::bench::seconds_per_call(name + " (b)", b, 0.05, 1));
  }
  std::nth_element(ta.begin(), ta.begin() + rounds / 2, ta.end());
  std::nth_element(tb.begin(), tb.begin() + rounds / 2, tb.end());
  return {ta[rounds / 2], tb[rounds / 2]};
}

void run(bml::bench::Report& report) {
  const bs::SensorModel m = bs::builtin_sensor("os1-128");
  const bs::RayBatch rays = world_rays(m);
  const double n = static_cast<double>(rays.size());
  std::vector<bs::Hit> hits(rays.size());

  // Primary rays, one thread: 16-wide coherent packets against single rays.
  bs::RayCaster packets({false, 1, true}), singles({false, 1, false}), two({false, 2, true});
  const bs::DemoScene scene = bs::build_demo_scene(packets, 24);
  bs::build_demo_scene(singles, 24);
  bs::build_demo_scene(two, 24);
  size_t hit_count = 0;
  packets.cast(rays, hits);
  for (const auto& h : hits) hit_count += h.hit();
  const auto [t_packet, t_single] = alternate(
      "embree packets / single rays, 1 thread", [&] { packets.cast(rays, hits); },
      [&] { singles.cast(rays, hits); });
  const auto [t_two, t_one] = alternate(
      "embree packets 2 / 1 threads", [&] { two.cast(rays, hits); }, [&] { packets.cast(rays, hits); });
  char note[200];
  std::snprintf(note, sizeof note, "OS1-128x1024 frame, %zu triangles, %zu occluders, %.0f%% rays hit",
                packets.triangle_count(), scene.occluders.size(), 100.0 * hit_count / n);
  report.compare("cast: coherent rtcIntersect16 packets, 1 thread", n / t_packet / 1e6,
                 "rtcIntersect1, 1 thread", n / t_single / 1e6, "Mrays/s", true, note);
  report.compare("cast: packets, 2 threads", n / t_two / 1e6, "packets, 1 thread", n / t_one / 1e6, "Mrays/s",
                 true);

  // The same rays through MuJoCo's mj_ray on the scene as primitives (one thread).
  MjScene mj(scene_mjcf(scene));
  const size_t mj_rays = rays.size();
  std::vector<double> mj_dist(rays.size(), -1.0);
  auto cast_mj = [&] {
    for (size_t i = 0; i < mj_rays; ++i) {
      const mjtNum p[3] = {rays.ox[i], rays.oy[i], rays.oz[i]}, v[3] = {rays.dx[i], rays.dy[i], rays.dz[i]};
      int geom = -1;
      mj_dist[i] = mj_ray(mj.model, mj.data, p, v, nullptr, 1, -1, &geom);
    }
  };
  const auto [t_embree, t_mj] = alternate(
      "embree packets / mj_ray, 1 thread", [&] { packets.cast(rays, hits); }, cast_mj);
  packets.cast(rays, hits);
  size_t agree = 0;
  for (size_t i = 0; i < mj_rays; ++i) {
    const bool a = hits[i].hit(), b = mj_dist[i] >= 0;
    agree += (a == b) && (!a || std::abs(hits[i].distance - mj_dist[i]) < 0.05);
  }
  std::snprintf(note, sizeof note, "%.1f%% of rays agree within 5 cm (figure: mesh vs ellipsoids)",
                100.0 * agree / mj_rays);
  report.compare("cast: Embree packets vs MuJoCo mj_ray, 1 thread", n / t_embree / 1e6, "mj_ray, 1 thread",
                 mj_rays / t_mj / 1e6, "Mrays/s", true, note);

  // Full rolling-shutter sweep: 64 slices, the figure deformed and refitted every slice.
  bs::RayCaster world({false, 0, true});
  bs::DemoScene ws = bs::build_demo_scene(world, 24);
  const bs::FiringSchedule schedule(m);
  const bs::WorldAtTime walk = bs::walking_figure(ws, 1.5, true);
  const bs::WorldAtTime walk_all = bs::walking_figure(ws, 1.5, false);
  const Eigen::Isometry3d mount(Eigen::Translation3d(0, 0, 1.2));
  const bs::SensorPoseAtTime pose = [&](double) { return mount; };
  bs::Sweep clean(schedule, nullptr);
  bs::SweepOptions rolling;
  rolling.slices = 64;
  bs::SweepOptions still;
  still.slices = 1;
  uint64_t frame = 0;
  auto roll = [&] {
    rolling.start_time_s = 0.1 * static_cast<double>(frame++);
    clean.run(world, walk, pose, rolling);
  };
  const auto [t_roll, t_still] =
      alternate("sweep 64 slices / 1 slice", roll, [&] { clean.run(world, nullptr, pose, still); });
  std::snprintf(note, sizeof note, "%d threads; %zu points per sweep", bml::cli::thread_count(),
                clean.run(world, walk, pose, rolling).size());
  report.compare("sweep: rolling shutter, 64 slices, deforming figure", 1.0 / t_roll, "static world, 1 slice",
                 1.0 / t_still, "sweeps/s", true, note);
  bs::SweepOptions unculled = rolling;
  unculled.cull = false;
  const auto [t_culled, t_unculled] = alternate("sweep culled / unculled", roll, [&] {
    unculled.start_time_s = 0.1 * static_cast<double>(frame++);
    clean.run(world, walk_all, pose, unculled);
  });
  report.compare("sweep: slice culling of the figure", 1.0 / t_culled, "figure posed every slice",
                 1.0 / t_unculled, "sweeps/s", true);
  const bs::NoiseModel noise(bs::NoiseConfig{}, m, 1);
  bs::Sweep noisy(schedule, &noise);
  const auto [t_noisy, t_plain] = alternate(
      "sweep with / without noise",
      [&] {
        rolling.start_time_s = 0.1 * static_cast<double>(frame++);
        noisy.run(world, walk, pose, rolling);
      },
      roll);
  report.compare("sweep: rolling shutter + default noise", 1.0 / t_noisy, "without noise", 1.0 / t_plain,
                 "sweeps/s", true);
}

void setup(CLI::App& bench) {
  bml::cli::add_bench_suite(bench, "sensors",
                            "Sensors: Embree packets vs single rays and MuJoCo mj_ray, rolling-shutter "
                            "sweeps (OS1-128 x 1024, ~10k-triangle figure, 24 occluders)",
                            run);
}

BML_CLI_COMMAND("bench", 20, setup);

}  // namespace
