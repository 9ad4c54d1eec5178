// `bmlicap inspect body [--body open|SMPL.npz|MakeHuman folder] --out body.png`: renders a grid
// of bodies (rows: shapes, columns: poses and views) ray-cast with the sensors' Embree caster,
// so a person can judge them; prints mesh statistics; --mjcf / --obj write the humanoid proxy
// and the rest mesh for the first shape.
#include <fmt/format.h>

#include <algorithm>
#include <bml/bodies/body_model.hpp>
#include <bml/bodies/frames.hpp>
#include <bml/bodies/mjcf_humanoid.hpp>
#include <bml/bodies/shape_space.hpp>
#include <bml/core/files.hpp>
#include <bml/core/image.hpp>
#include <bml/core/rng.hpp>
#include <bml/sensors/ray_caster.hpp>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "command.hpp"

namespace {

namespace bb = bml::bodies;
namespace bs = bml::sensors;

struct Options {
  std::string body = "open";
  std::string out = "body.png";
  std::string mjcf;
  std::string obj;
  uint64_t seed = 1;
};

struct Shape {
  std::string label;
  Eigen::VectorXd beta;
};

struct PoseView {
  std::string label;
  bb::Pose pose;
  Eigen::Vector3d look;  // world direction the camera looks along
  bool parts;            // colour by body part
};

// Sets joint `name`'s axis-angle in a pose.
void set(bb::Pose& p, const char* name, double x, double y, double z) {
  p.segment<3>(3 * bb::joint_index(name)) = Eigen::Vector3d(x, y, z);
}

std::vector<PoseView> pose_views() {
  bb::Pose walk = bb::Pose::Zero();
  set(walk, "left_hip", -0.5, 0, 0);
  set(walk, "left_knee", 0.3, 0, 0);
  set(walk, "right_hip", 0.35, 0, 0);
  set(walk, "right_knee", 0.6, 0, 0);
  set(walk, "right_ankle", -0.2, 0, 0);
  set(walk, "left_shoulder", 0.3, 0, -1.25);
  set(walk, "right_shoulder", -0.3, 0, 1.25);
  set(walk, "left_elbow", 0, -0.5, 0);
  set(walk, "right_elbow", 0, 0.5, 0);
  bb::Pose crouch = bb::Pose::Zero();
  set(crouch, "left_hip", -1.5, 0, -0.1);
  set(crouch, "right_hip", -1.5, 0, 0.1);
  set(crouch, "left_knee", 2.0, 0, 0);
  set(crouch, "right_knee", 2.0, 0, 0);
  set(crouch, "left_ankle", -0.4, 0, 0);
  set(crouch, "right_ankle", -0.4, 0, 0);
  set(crouch, "spine1", 0.35, 0, 0);
  set(crouch, "left_shoulder", 0, -1.2, -0.3);
  set(crouch, "right_shoulder", 0, 1.2, 0.3);
  bb::Pose wave = bb::Pose::Zero();
  set(wave, "left_shoulder", 0, 0, -1.3);
  set(wave, "right_shoulder", 0, 0, -1.2);
  set(wave, "right_elbow", 0, 0, -1.2);
  set(wave, "head", 0.15, 0.3, 0);
  const Eigen::Vector3d front(-1, 0, 0), side(0, -1, 0);
  return {{"T-pose, front", bb::Pose::Zero(), front, false},
          {"T-pose, left side", bb::Pose::Zero(), side, false},
          {"walking, 3/4 view", walk, Eigen::Vector3d(-1, -0.8, 0).normalized(), false},
          {"crouch and reach, side", crouch, side, false},
          {"waving, body parts", wave, front, true}};
}

std::vector<Shape> shapes(const bb::BodyModel& body, uint64_t seed) {
  const int nb = body.num_betas();
  const auto b = [&](std::initializer_list<std::pair<int, double>> set) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(nb);
    for (auto [i, x] : set)
      if (i < nb) v[i] = x;
    return v;
  };
  std::vector<Shape> s = {{"beta = 0", b({})}};
  if (nb == 0) return s;
  if (body.name() == "open") {
    bml::Stream stream(seed, 0, "inspect/body");
    s.push_back({"tall, heavy (stature +2, mass +2)", b({{0, 2.0}, {1, 2.0}})});
    s.push_back({"short, slim, long legs (-2, -1.5, +2)", b({{0, -2.0}, {1, -1.5}, {4, 2.0}})});
    s.push_back({fmt::format("sampled adult (seed {})", seed), bb::sample_beta(stream)});
  } else {
    s.push_back({"beta[0] = +2", b({{0, 2.0}})});
    s.push_back({"beta[0] = -2", b({{0, -2.0}})});
    s.push_back({"beta[1] = +2", b({{1, 2.0}})});
  }
  return s;
}

// One ray-cast, shaded picture of a mesh (body frame vertices) standing on the cell's floor.
void render_cell(bml::Canvas& canvas, int x0, int y0, int w, int h, double metres_per_px,
                 const bb::Vertices& v_body, const bb::BodyModel& body, const PoseView& view) {
  const bb::Faces& f = body.faces();
  std::vector<Eigen::Vector3d> p(size_t(v_body.rows()));
  for (Eigen::Index i = 0; i < v_body.rows(); ++i)
    p[size_t(i)] = bb::body_to_world(v_body.row(i).transpose());
  double zmin = 1e9;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& q : p) zmin = std::min(zmin, q.z()), centre += q / double(p.size());
  // Smooth vertex normals for shading.
  std::vector<Eigen::Vector3d> n(p.size(), Eigen::Vector3d::Zero());
  bs::TriangleMesh mesh;
  for (const auto& q : p) mesh.add_vertex(q.cast<float>());
  for (Eigen::Index t = 0; t < f.rows(); ++t) {
    const Eigen::Vector3d fn =
        (p[size_t(f(t, 1))] - p[size_t(f(t, 0))]).cross(p[size_t(f(t, 2))] - p[size_t(f(t, 0))]);
    for (int e = 0; e < 3; ++e) n[size_t(f(t, e))] += fn;
    mesh.add_triangle(uint32_t(f(t, 0)), uint32_t(f(t, 1)), uint32_t(f(t, 2)));
  }
  for (auto& q : n) q.normalize();
  bs::RayCaster caster;
  bs::SurfaceLabels labels;
  labels.semantic = bs::SemanticClass::Human;
  caster.add_static_mesh(mesh, labels);
  caster.commit();

  // Orthographic camera: `look` horizontal, Z up, the floor 12 px above the cell's bottom.
  const Eigen::Vector3d fwd = view.look.normalized(), up = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d right = fwd.cross(up).normalized();
  bs::RayBatch rays;
  rays.resize(size_t(w) * size_t(h));
  for (int py = 0; py < h; ++py)
    for (int px = 0; px < w; ++px) {
      const size_t i = size_t(py) * size_t(w) + size_t(px);
      Eigen::Vector3d o = centre - 5.0 * fwd + (px - w / 2.0) * metres_per_px * right;
      o.z() = zmin + (h - 12 - py) * metres_per_px;
      rays.ox[i] = float(o.x()), rays.oy[i] = float(o.y()), rays.oz[i] = float(o.z());
      rays.dx[i] = float(fwd.x()), rays.dy[i] = float(fwd.y()), rays.dz[i] = float(fwd.z());
      rays.t[i] = 0.0;
    }
  std::vector<bs::Hit> hits;
  caster.cast(rays, hits);
  const Eigen::Vector3d light = (-fwd + 0.6 * up + 0.4 * right).normalized();
  canvas.rect(x0, y0 + h - 12, w, 1, {150, 150, 160}, true);
  for (int py = 0; py < h; ++py)
    for (int px = 0; px < w; ++px) {
      const bs::Hit& hit = hits[size_t(py) * size_t(w) + size_t(px)];
      if (!hit.hit()) continue;
      const int t = int(hit.primitive);
      const double u = hit.u, vv = hit.v;
      Eigen::Vector3d nn =
          (1 - u - vv) * n[size_t(f(t, 0))] + u * n[size_t(f(t, 1))] + vv * n[size_t(f(t, 2))];
      nn.normalize();
      const double shade = 0.22 + 0.78 * std::max(0.0, nn.dot(light));
      bml::Rgb c{224, 186, 160};
      if (view.parts) {
        const int corner = u > vv ? (u > 1 - u - vv ? 1 : 0) : (vv > 1 - u - vv ? 2 : 0);
        c = bml::label_color(body.parts()[size_t(f(t, corner))] + 1);
      }
      canvas.pixel(x0 + px, y0 + py, {uint8_t(c.r * shade), uint8_t(c.g * shade), uint8_t(c.b * shade)});
    }
}

std::string obj_text(const bb::Vertices& v, const bb::Faces& f) {
  std::string s = "# bmlicap body, SMPL body frame (Y up, +Z forward), metres\n";
  for (Eigen::Index i = 0; i < v.rows(); ++i)
    s += fmt::format("v {:.6f} {:.6f} {:.6f}\n", v(i, 0), v(i, 1), v(i, 2));
  for (Eigen::Index i = 0; i < f.rows(); ++i)
    s += fmt::format("f {} {} {}\n", f(i, 0) + 1, f(i, 1) + 1, f(i, 2) + 1);
  return s;
}

double volume(const bb::Vertices& v, const bb::Faces& f) {
  double vol = 0;
  for (Eigen::Index i = 0; i < f.rows(); ++i)
    vol += Eigen::Vector3d(v.row(f(i, 0)))
               .dot(Eigen::Vector3d(v.row(f(i, 1))).cross(Eigen::Vector3d(v.row(f(i, 2))))) /
           6;
  return vol;
}

void run(const Options& o) {
  const auto body = bb::load_body(o.body);
  const auto rows = shapes(*body, o.seed);
  const auto cols = pose_views();
  std::printf("body %s: %d vertices, %d faces, %d shape coefficients\n", body->name().c_str(),
              body->num_vertices(), body->num_faces(), body->num_betas());

  const int cell_w = 270, cell_h = 330, label_w = 200, header = 40;
  const double metres_per_px = 2.2 / (cell_h - 20);
  bml::Canvas canvas(label_w + cell_w * int(cols.size()), header + cell_h * int(rows.size()),
                     {250, 250, 252});
  canvas.text(10, 18,
              fmt::format("bmlicap inspect body: {} ({} vertices)", body->name(), body->num_vertices()),
              {20, 20, 20}, 14);
  for (size_t c = 0; c < cols.size(); ++c)
    canvas.text(label_w + cell_w * double(c) + 10, header - 8, cols[c].label, {60, 60, 60}, 12);
  for (size_t r = 0; r < rows.size(); ++r) {
    const bb::Skinner skinner = body->skinner(rows[r].beta);
    const double height = bb::stature(skinner.rest_vertices());
    const double vol = volume(skinner.rest_vertices(), body->faces());
    std::printf("  %-40s stature %.3f m, volume %.4f m^3 (~%.0f kg at 985 kg/m^3)\n", rows[r].label.c_str(),
                height, vol, vol * 985);
    const double y = header + cell_h * double(r);
    canvas.text(10, y + cell_h / 2.0, rows[r].label, {20, 20, 20}, 12);
    canvas.text(10, y + cell_h / 2.0 + 18, fmt::format("stature {:.2f} m", height), {90, 90, 90}, 11);
    for (size_t c = 0; c < cols.size(); ++c) {
      const bb::PosedBody posed = skinner.pose(cols[c].pose, Eigen::Vector3d::Zero());
      render_cell(canvas, label_w + cell_w * int(c), int(y), cell_w, cell_h, metres_per_px, posed.vertices,
                  *body, cols[c]);
    }
  }
  canvas.write_png(o.out);
  std::printf("wrote %s\n", o.out.c_str());
  if (!o.mjcf.empty()) {
    bml::write_file_atomic(o.mjcf, bb::mjcf_humanoid(*body, rows[0].beta));
    std::printf("wrote %s\n", o.mjcf.c_str());
  }
  if (!o.obj.empty()) {
    bml::write_file_atomic(o.obj, obj_text(body->rest_vertices(rows[0].beta), body->faces()));
    std::printf("wrote %s\n", o.obj.c_str());
  }
}

void setup(CLI::App& inspect) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd =
      inspect.add_subcommand("body", "Render bodies (shapes x poses) to a PNG and print mesh statistics");
  cmd->add_option("--body", o->body, "open (default), an SMPL model .npz, or a MakeHuman folder");
  cmd->add_option("--out", o->out, "PNG to write")->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of the sampled shape row")->capture_default_str();
  cmd->add_option("--mjcf", o->mjcf, "Also write the MuJoCo humanoid (MJCF) for beta = 0");
  cmd->add_option("--obj", o->obj, "Also write the rest mesh for beta = 0 as OBJ");
  cmd->callback([o] { run(*o); });
}

BML_CLI_COMMAND("inspect", 30, setup);

}  // namespace
