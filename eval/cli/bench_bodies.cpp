// `bmlicap bench bodies`: body-model costs. LBS of one posed body on one core
// (sparse 4-influence Skinner) against the naive dense Eigen LBS measured in
// the same run; sequence posing over all threads; building the open body.
#include <tbb/global_control.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "bml/bodies/body_model.hpp"
#include "bml/bodies/bvh.hpp"
#include "bml/bodies/retarget.hpp"
#include "bml/bodies/shape_space.hpp"
#include "bml/core/bench.hpp"
#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "bml/core/rng.hpp"
#include "command.hpp"

namespace {

namespace bb = bml::bodies;

bb::Pose random_pose(bml::Stream& s) {
  bb::Pose p;
  for (int i = 0; i < p.size(); ++i) p[i] = s.normal(0.0, 0.3);
  return p;
}

// The naive reference: dense skin weights over all 24 joints, T = W A, then
// each vertex transformed by its blended 3x4 matrix.
void naive_lbs(const Eigen::MatrixXd& dense_w, const bb::Vertices& rest, const bb::Joints& joints,
               const bb::Pose& pose, bb::Vertices& out) {
  const auto g = bb::forward_kinematics(joints, pose, Eigen::Vector3d::Zero());
  Eigen::Matrix<double, bb::kNumJoints, 12> a;
  for (int k = 0; k < bb::kNumJoints; ++k) {
    Eigen::Matrix<double, 3, 4> m;
    m.leftCols<3>() = g[size_t(k)].linear();
    m.col(3) = g[size_t(k)].translation() - g[size_t(k)].linear() * joints.row(k).transpose();
    a.row(k) = Eigen::Map<const Eigen::Matrix<double, 1, 12>>(m.data());
  }
  const Eigen::Matrix<double, Eigen::Dynamic, 12, Eigen::RowMajor> t = dense_w * a;
  for (Eigen::Index v = 0; v < rest.rows(); ++v) {
    const Eigen::Map<const Eigen::Matrix<double, 3, 4>> m(t.row(v).data());
    out.row(v) = (m.leftCols<3>() * rest.row(v).transpose() + m.col(3)).transpose();
  }
}

void lbs_figures(bml::bench::Report& report) {
  const auto body = bb::open_body();
  bml::Stream s(1, 0, "bench/bodies");
  const Eigen::VectorXd beta = bb::sample_beta(s);
  const bb::Pose pose = random_pose(s);
  const bb::Skinner skinner = body->skinner(beta);
  const std::string note = std::to_string(body->num_vertices()) + " vertices, one core";

  // One pose on one core.
  bb::PosedBody posed;
  double t_fast = 0, t_naive = 0;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    t_fast = bml::bench::seconds_per_call("skinner pose",
                                          [&] { skinner.pose_into(pose, Eigen::Vector3d::Zero(), posed); });
    const Eigen::MatrixXd dense_w(body->weights());
    bb::Vertices out(body->num_vertices(), 3);
    t_naive = bml::bench::seconds_per_call("naive dense lbs", [&] {
      naive_lbs(dense_w, skinner.rest_vertices(), skinner.rest_joints(), pose, out);
    });
  }
  report.compare("lbs: one open-body pose (sparse Skinner)", t_fast * 1e6, "naive dense Eigen LBS (W*A)",
                 t_naive * 1e6, "us", false, note);

  // A 120-frame sequence over all threads, per frame.
  const int frames = 120;
  bb::PoseSequence poses(frames, 72);
  bb::TransSequence trans = bb::TransSequence::Zero(frames, 3);
  for (int t = 0; t < frames; ++t) poses.row(t) = random_pose(s).transpose();
  std::vector<bb::PosedBody> seq;
  const double t_seq =
      bml::bench::seconds_per_call("pose sequence", [&] { skinner.pose_sequence_into(poses, trans, seq); });
  report.compare("lbs: 120-frame sequence per frame, all threads", t_seq / frames * 1e6,
                 "sparse Skinner, one core", t_fast * 1e6, "us", false,
                 std::to_string(bml::cli::thread_count()) + " threads");
}

// ---- [B2] motion-source figures (BVH import of 131_01.bvh) belong here ----
// The naive reference import: std::istringstream tokens, then per frame the
// global transform of every joint recomposed from the root down its chain.
struct NaiveBvh {
  struct Joint {
    int parent;
    Eigen::Vector3d offset;
    std::vector<std::string> channels;
  };
  std::vector<Joint> joints;
  int frames = 0, channels = 0;
  std::vector<double> values;
};

NaiveBvh naive_bvh_parse(const std::string& text) {
  NaiveBvh b;
  auto& joints = b.joints;
  std::vector<int> open;  // joint of each open brace, -1 for an End Site
  std::istringstream in(text);
  std::string tok;
  int current = -1;
  bool site = false;
  while (in >> tok && tok != "MOTION") {
    if (tok == "ROOT" || tok == "JOINT") {
      in >> tok;
      joints.push_back({open.empty() ? -1 : open.back(), Eigen::Vector3d::Zero(), {}});
      current = static_cast<int>(joints.size()) - 1;
      site = false;
    } else if (tok == "End") {
      in >> tok;
      site = true;
    } else if (tok == "{") {
      open.push_back(site ? -1 : current);
    } else if (tok == "}") {
      open.pop_back();
      site = false;
    } else if (tok == "OFFSET") {
      Eigen::Vector3d o;
      in >> o.x() >> o.y() >> o.z();
      if (!site) joints[static_cast<size_t>(current)].offset = o;
    } else if (tok == "CHANNELS") {
      int n = 0;
      in >> n;
      for (int i = 0; i < n; ++i) {
        in >> tok;
        joints[static_cast<size_t>(current)].channels.push_back(tok);
      }
    }
  }
  double dt = 0;
  in >> tok >> b.frames >> tok >> tok >> dt;
  for (const auto& j : joints) b.channels += static_cast<int>(j.channels.size());
  b.values.resize(static_cast<size_t>(b.frames) * static_cast<size_t>(b.channels));
  for (double& v : b.values) in >> v;
  return b;
}

// Joint positions of one frame: local transforms, then each chain composed from the root.
std::vector<Eigen::Vector3d> naive_bvh_positions(const NaiveBvh& b, int frame) {
  const auto& joints = b.joints;
  const int channels = b.channels;
  const auto& values = b.values;
  std::vector<Eigen::Affine3d> local(joints.size());
  size_t c = static_cast<size_t>(frame) * static_cast<size_t>(channels);
  for (size_t j = 0; j < joints.size(); ++j) {
    Eigen::Affine3d m = Eigen::Affine3d::Identity();
    Eigen::Vector3d t = joints[j].offset;
    for (const std::string& ch : joints[j].channels) {
      const double v = values[c++];
      if (ch == "Xposition")
        t.x() += v;
      else if (ch == "Yposition")
        t.y() += v;
      else if (ch == "Zposition")
        t.z() += v;
      else
        m.rotate(Eigen::AngleAxisd(v * M_PI / 180.0, ch == "Xrotation"   ? Eigen::Vector3d::UnitX()
                                                     : ch == "Yrotation" ? Eigen::Vector3d::UnitY()
                                                                         : Eigen::Vector3d::UnitZ()));
    }
    local[j] = Eigen::Translation3d(t) * m;
  }
  std::vector<Eigen::Vector3d> out(joints.size());
  for (size_t j = 0; j < joints.size(); ++j) {
    Eigen::Affine3d g = local[j];
    for (int p = joints[j].parent; p >= 0; p = joints[static_cast<size_t>(p)].parent)
      g = local[static_cast<size_t>(p)] * g;
    out[j] = g.translation();
  }
  return out;
}

void motion_figures(bml::bench::Report& report) {
  const char* env = std::getenv("BML_SHARED_DATA");
  const std::filesystem::path file =
      std::filesystem::path(env ? env : "../shared/data") / "mocap/cmu/131_01.bvh";
  if (!std::filesystem::exists(file)) {
    std::fprintf(stderr, "bench bodies: %s not found (set BML_SHARED_DATA); BVH figures skipped\n",
                 file.string().c_str());
    return;
  }
  const std::string text = bml::read_file(file);
  const bb::BvhMotion probe = bb::parse_bvh(text, file.string());
  const int frames = probe.num_frames();

  // Same positions from both, so the reference does the same work.
  const auto naive = naive_bvh_positions(naive_bvh_parse(text), frames / 2);
  const auto ours = probe.pose(frames / 2).position;
  for (size_t j = 0; j < ours.size(); ++j)
    if ((naive[j] - ours[j]).norm() > 1e-9)
      throw bml::RuntimeError("bench bodies: naive BVH reference disagrees at joint " + std::to_string(j));

  // Parse and forward kinematics of every frame, one core.
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  volatile double sink = 0;
  const double t_ours = bml::bench::seconds_per_call("bvh parse + fk", [&] {
    const bb::BvhMotion m = bb::parse_bvh(text, file.string());
    for (int t = 0; t < m.num_frames(); ++t) sink = m.pose(t).position.back().x();
  });
  const double t_naive = bml::bench::seconds_per_call("naive bvh parse + fk", [&] {
    const NaiveBvh b = naive_bvh_parse(text);
    for (int t = 0; t < b.frames; ++t) sink = naive_bvh_positions(b, t).back().x();
  });
  const std::string note =
      std::to_string(frames) + " frames, " + std::to_string(probe.joints.size()) + " joints, one core";
  report.compare("bvh import: 131_01.bvh parse + FK of all frames", t_ours * 1e3,
                 "naive istringstream parse + per-joint chain FK (Eigen)", t_naive * 1e3, "ms", false, note);

  // The whole import as the tools use it: parse, retarget onto SMPL's 24 joints, lift to ground.
  const double t_import = bml::bench::seconds_per_call("bvh import + retarget", [&] {
    sink = bb::retarget(bb::parse_bvh(text, file.string())).clip.trans(0, 0);
  });
  report.add("bvh import: 131_01.bvh parse + retarget to SMPL", frames / t_import, "frames/s", note);
}

void run(bml::bench::Report& report) {
  lbs_figures(report);
  motion_figures(report);
}

void setup(CLI::App& bench) {
  bml::cli::add_bench_suite(bench, "bodies",
                            "Body model: LBS of one pose on one core (vs naive dense Eigen LBS), "
                            "sequence posing; motion import",
                            run);
}

BML_CLI_COMMAND("bench", 20, setup);

}  // namespace
