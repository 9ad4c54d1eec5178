// `bmlicap inspect motion IN`: renders a motion (BVH, AMASS .npz or the
// procedural library) as PNG stick-figure filmstrips and a top-down root
// trajectory, and with --npz writes it as an SMPL-convention archive.
#include <algorithm>
#include <bml/bodies/amass.hpp>
#include <bml/bodies/body_model.hpp>
#include <bml/bodies/procedural_motion.hpp>
#include <bml/bodies/retarget.hpp>
#include <bml/core/error.hpp>
#include <bml/core/image.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "command.hpp"

namespace {

namespace bb = bml::bodies;
namespace fs = std::filesystem;

struct Options {
  std::string input;
  std::string out_dir = "inspect_motion";
  std::string npz;
  double fps = 0.0;
  int panels = 8;
  uint64_t seed = 0, index = 0;
  double duration = 12.0;
  std::string actions, path = "random_walk";
  std::string body = "reference";
};

// The skeleton motions are shown on: its rest joints and how high its foot joints sit.
struct Skeleton {
  bb::Joints rest;
  double foot_joint_height = bb::kFootJointHeight;
};

Skeleton skeleton(const std::string& spec) {
  if (spec == "reference") return {bb::reference_rest_joints(), bb::kFootJointHeight};
  const auto body = bb::load_body(spec);
  const Eigen::VectorXd beta = Eigen::VectorXd::Zero(body->num_betas());
  const bb::Joints rest = body->rest_joints(beta);
  return {rest, bb::foot_joint_height(rest, body->rest_vertices(beta))};
}

// A loaded motion plus, when the source knows them, its foot contacts.
struct Loaded {
  bb::MotionClip clip;
  std::string description;
  Eigen::Matrix<bool, Eigen::Dynamic, 2> contact;
};

Loaded load(const Options& o, const Skeleton& sk) {
  const bb::Joints& rest = sk.rest;
  Loaded l;
  const fs::path in(o.input);
  if (o.input == "procedural") {
    bb::ProceduralOptions p;
    p.duration = o.duration;
    if (o.fps > 0) p.fps = o.fps;
    p.path = bb::parse_path(o.path);
    p.rest_joints = rest;
    p.foot_joint_height = sk.foot_joint_height;
    std::stringstream names(o.actions);
    for (std::string a; std::getline(names, a, ',');)
      if (!a.empty()) p.actions.push_back(bb::parse_action(a));
    bb::ProceduralMotion m = bb::procedural_motion(p, o.seed, o.index);
    l.clip = std::move(m.clip);
    l.contact = m.contact;
    l.description = "procedural seed " + std::to_string(o.seed) + " index " + std::to_string(o.index) + ":";
    for (const auto& s : m.segments) l.description += " " + std::string(bb::action_name(s.action));
    return l;
  }
  const std::string ext = in.extension().string();
  if (ext == ".bvh" || ext == ".BVH") {
    bb::RetargetOptions r;
    r.fps = o.fps;
    r.rest_joints = rest;
    r.foot_joint_height = sk.foot_joint_height;
    const bb::RetargetResult res = bb::load_bvh_motion(in, r);
    l.clip = res.clip;
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s: %s skeleton, unit %s (%.4f m), height %.2f m, %s",
                  in.filename().string().c_str(), std::string(bb::style_name(res.report.style)).c_str(),
                  res.report.unit_name.c_str(), res.report.unit_m, res.report.height_m,
                  res.report.dropped_tpose_frame ? "T-pose frame dropped" : "no T-pose frame");
    l.description = buf;
    return l;
  }
  if (ext == ".npz") {
    bb::AmassOptions a;
    a.fps = o.fps;
    a.rest_joints = rest;
    l.clip = bb::load_amass(in, a);
    l.description = in.filename().string() + ": AMASS-style archive";
    return l;
  }
  throw bml::InputError(o.input + ": unknown motion input (expected a .bvh, an .npz or 'procedural')");
}

const bml::Rgb kLeft{40, 90, 200}, kRight{200, 50, 40}, kCentre{30, 30, 30}, kGround{150, 150, 150},
    kContact{20, 170, 60};

// Limb colour of the bone from a joint to its parent.
bml::Rgb bone_color(int k) {
  static const bool left[bb::kNumJoints] = {0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0,
                                            0, 1, 0, 0, 1, 0, 1, 0, 1, 0, 1, 0};
  static const bool right[bb::kNumJoints] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1,
                                             0, 0, 1, 0, 0, 1, 0, 1, 0, 1, 0, 1};
  return left[k] ? kLeft : right[k] ? kRight : kCentre;
}

// One stick figure, projected on (axis_u, y), centred on the pelvis horizontally.
void draw_figure(bml::Canvas& c, const bb::Joints& j, int axis_u, double sign_u, double cx, double ground_y,
                 double scale, const bool contact[2]) {
  const double u0 = j(0, axis_u);
  auto px = [&](int k) { return cx + sign_u * (j(k, axis_u) - u0) * scale; };
  auto py = [&](int k) { return ground_y - j(k, 1) * scale; };
  for (int k = 1; k < bb::kNumJoints; ++k)
    c.line(px(bb::kParents[k]), py(bb::kParents[k]), px(k), py(k), bone_color(k), 3.0);
  c.circle(px(15), py(15) - 0.06 * scale, 0.09 * scale, kCentre, false);
  const int feet[2] = {10, 11};
  for (int s = 0; s < 2; ++s)
    if (contact[s]) c.circle(px(feet[s]), py(feet[s]), 5, kContact, true);
}

void write_filmstrip(const fs::path& file, const Loaded& l, const std::vector<bb::Joints>& joints,
                     const Eigen::Matrix<bool, Eigen::Dynamic, 2>& contact, int panels) {
  const int pw = 210, ph = 290, top = 40, label = 20;
  const double scale = 125.0;
  bml::Canvas c(pw * panels, top + 2 * (ph + label), {255, 255, 255});
  c.text(8, 24, l.description, kCentre, 14);
  const int frames = static_cast<int>(joints.size());
  for (int i = 0; i < panels; ++i) {
    const int t = panels == 1 ? 0 : static_cast<int>(std::lround(i * (frames - 1.0) / (panels - 1)));
    const bool con[2] = {contact(t, 0), contact(t, 1)};
    // Row 1: body-frame x-y plane (seen from +Z); row 2: z-y plane (seen from +X).
    for (int row = 0; row < 2; ++row) {
      const double y0 = top + row * (ph + label);
      const double ground = y0 + ph - 20;
      c.line(i * pw + 5, ground, (i + 1) * pw - 5, ground, kGround, 1.5);
      draw_figure(c, joints[t], row == 0 ? 0 : 2, row == 0 ? 1.0 : -1.0, i * pw + pw / 2.0, ground, scale,
                  con);
      char buf[64];
      std::snprintf(buf, sizeof buf, "%s  t=%.2fs  #%d", row == 0 ? "view on x-y" : "view on z-y",
                    t / l.clip.fps, t);
      c.text(i * pw + 8, y0 + ph + 12, buf, kCentre, 11);
    }
  }
  c.write_png(file);
}

void write_trajectory(const fs::path& file, const Loaded& l, const std::vector<bb::Joints>& joints,
                      const Eigen::Matrix<bool, Eigen::Dynamic, 2>& contact) {
  const int size = 640, margin = 50;
  double lo_x = 1e9, hi_x = -1e9, lo_z = 1e9, hi_z = -1e9;
  for (const auto& j : joints)
    for (int k : {0, 10, 11}) {
      lo_x = std::min(lo_x, j(k, 0)), hi_x = std::max(hi_x, j(k, 0));
      lo_z = std::min(lo_z, j(k, 2)), hi_z = std::max(hi_z, j(k, 2));
    }
  const double span = std::max({hi_x - lo_x, hi_z - lo_z, 1.0});
  const double scale = (size - 2 * margin) / span;
  const double cx = 0.5 * (lo_x + hi_x), cz = 0.5 * (lo_z + hi_z);
  // Top-down, looking along -Y: +Z up the page, +X to the left (right-handed).
  auto px = [&](double x) { return size / 2.0 - (x - cx) * scale; };
  auto py = [&](double z) { return size / 2.0 - (z - cz) * scale; };
  bml::Canvas c(size, size + 30, {255, 255, 255});
  for (double g = std::floor(cx - span); g <= cx + span; g += 1.0)
    c.line(px(g), 0, px(g), size, {230, 230, 230});
  for (double g = std::floor(cz - span); g <= cz + span; g += 1.0)
    c.line(0, py(g), size, py(g), {230, 230, 230});
  // Footprints where a foot touches down.
  for (size_t t = 0; t < joints.size(); ++t)
    for (int s = 0; s < 2; ++s)
      if (contact(static_cast<long>(t), s) && (t == 0 || !contact(static_cast<long>(t) - 1, s)))
        c.circle(px(joints[t](10 + s, 0)), py(joints[t](10 + s, 2)), 3.5, s == 0 ? kLeft : kRight, true);
  // Pelvis path coloured by time, with the facing direction once per second.
  const int n = static_cast<int>(joints.size());
  for (int t = 1; t < n; ++t)
    c.line(px(joints[t - 1](0, 0)), py(joints[t - 1](0, 2)), px(joints[t](0, 0)), py(joints[t](0, 2)),
           bml::colormap(t / std::max(1.0, n - 1.0)), 2.5);
  const int every = std::max(1, static_cast<int>(std::lround(l.clip.fps)));
  for (int t = 0; t < n; t += every) {
    const Eigen::Vector3d f =
        bb::axis_angle_to_matrix(l.clip.poses.row(t).head<3>().transpose()) * Eigen::Vector3d::UnitZ();
    const double x = joints[t](0, 0), z = joints[t](0, 2);
    c.line(px(x), py(z), px(x + 0.4 * f.x()), py(z + 0.4 * f.z()), kCentre, 1.5);
  }
  char buf[160];
  std::snprintf(buf, sizeof buf,
                "pelvis path (top view, grid 1 m, colour = time), facing ticks 1/s, %d frames", n);
  c.text(8, size + 20, buf, kCentre, 12);
  c.write_png(file);
}

void setup(CLI::App& inspect) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = inspect.add_subcommand(
      "motion",
      "Render a motion (.bvh retargeted to SMPL, AMASS .npz, or 'procedural') as PNG "
      "stick-figure filmstrips and a top-down trajectory; --npz writes it as SMPL .npz");
  cmd->add_option("input", o->input, "A .bvh file, an AMASS-style .npz, or 'procedural'")->required();
  cmd->add_option("-o,--out", o->out_dir, "Folder for the PNG files");
  cmd->add_option("--npz", o->npz, "Also write the motion as SMPL .npz (poses, trans, betas, joints, fps)");
  cmd->add_option("--fps", o->fps, "Resample to this frame rate (0 keeps the source's)");
  cmd->add_option("--panels", o->panels, "Frames in the filmstrip")->check(CLI::Range(1, 32));
  cmd->add_option("--body", o->body,
                  "Skeleton to show the motion on: 'reference' (default), 'open', an SMPL .npz "
                  "or a MakeHuman folder (rest joints at beta = 0)");
  cmd->add_option("--seed", o->seed, "Procedural: seed");
  cmd->add_option("--index", o->index, "Procedural: sequence index");
  cmd->add_option("--duration", o->duration, "Procedural: seconds");
  cmd->add_option("--actions", o->actions, "Procedural: comma-separated actions (default: drawn)");
  cmd->add_option("--path", o->path, "Procedural: straight, curved or random_walk");
  cmd->callback([o] {
    const Skeleton sk = skeleton(o->body);
    const bb::Joints& rest = sk.rest;
    const Loaded l = load(*o, sk);
    const std::vector<bb::Joints> joints = bb::clip_joints(l.clip, rest);
    // Contacts: the source's own, else soles within 2 cm of the ground.
    Eigen::Matrix<bool, Eigen::Dynamic, 2> contact = l.contact;
    if (contact.rows() != l.clip.frames()) {
      const Eigen::MatrixX2d soles = bb::sole_heights(joints, bb::foot_clearance(rest, sk.foot_joint_height));
      contact = (soles.array() < 0.02).matrix();
    }
    fs::create_directories(o->out_dir);
    const std::string stem = l.clip.name.empty() ? "motion" : l.clip.name;
    const fs::path strip = fs::path(o->out_dir) / (stem + "_frames.png");
    const fs::path path = fs::path(o->out_dir) / (stem + "_trajectory.png");
    write_filmstrip(strip, l, joints, contact, o->panels);
    write_trajectory(path, l, joints, contact);
    std::printf("%s\n%d frames at %.2f fps (%.2f s)\nwrote %s\nwrote %s\n", l.description.c_str(),
                l.clip.frames(), l.clip.fps, l.clip.duration(), strip.string().c_str(),
                path.string().c_str());
    if (!o->npz.empty()) {
      bb::save_smpl_npz(o->npz, l.clip, rest);
      std::printf("wrote %s\n", o->npz.c_str());
    }
  });
}

BML_CLI_COMMAND("inspect", 30, setup);

}  // namespace
