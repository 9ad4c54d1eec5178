// `bmlicap bench repr`: the motion representation. (1) Fit + TAD of one 32-frame x 24-joint
// window at all three levels, on one core, against a dense Eigen least-squares reference
// (LU for the fine chain, a QR per segment and joint for TAD) measured in the same run.
// (2) The compression study (method doc §13) on the chosen motion, as a table, CSV, PNG and
// with --json one row per result.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "bml/capture/compression_study.hpp"
#include "bml/capture/levels.hpp"
#include "bml/capture/resample.hpp"
#include "bml/capture/synthetic_motion.hpp"
#include "bml/core/bench.hpp"
#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "bml/eval/motion_input.hpp"
#include "command.hpp"

namespace {

using bml::capture::BezierChain;
using bml::capture::Trajectory;

struct Options {
  std::vector<std::string> motion = {"synthetic"};
  double fps = 0.0;
  int clips = 8;
  int frames = 320;
  int window = 32;
  uint64_t seed = 1;
  std::string out;
  std::string json;
};

// Reference fine chain: the same natural-spline system as a dense matrix, solved by LU.
BezierChain dense_fine_chain(const Trajectory& j) {
  const int n = static_cast<int>(j.rows());
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd rhs(n, j.cols());
  a(0, 0) = 2.0;
  a(0, 1) = 1.0;
  rhs.row(0) = 3.0 * (j.row(1) - j.row(0));
  for (int t = 1; t + 1 < n; ++t) {
    a(t, t - 1) = 1.0;
    a(t, t) = 4.0;
    a(t, t + 1) = 1.0;
    rhs.row(t) = 3.0 * (j.row(t + 1) - j.row(t - 1));
  }
  a(n - 1, n - 2) = 1.0;
  a(n - 1, n - 1) = 2.0;
  rhs.row(n - 1) = 3.0 * (j.row(n - 1) - j.row(n - 2));
  const Eigen::MatrixXd d = a.partialPivLu().solve(rhs);
  BezierChain chain;
  chain.knots = bml::capture::frame_knots(n);
  chain.anchors = j;
  chain.in_handles = j - d / 3.0;
  chain.out_handles = j + d / 3.0;
  return chain;
}

// Reference TAD: per segment and joint, sample the fine curve and solve the stacked
// 3(Q+1) x 2 least-squares system with Householder QR.
BezierChain dense_tad(const BezierChain& fine, const std::vector<int>& anchors) {
  const int m = static_cast<int>(anchors.size());
  const int joints = fine.coords() / 3;
  BezierChain out;
  out.knots.resize(m);
  out.anchors.resize(m, fine.coords());
  out.in_handles.resize(m, fine.coords());
  out.out_handles.resize(m, fine.coords());
  Trajectory tangent(m, fine.coords());
  for (int i = 0; i < m; ++i) {
    out.knots[i] = anchors[i];
    out.anchors.row(i) = fine.anchors.row(anchors[i]);
    const Eigen::RowVectorXd v = bml::capture::knot_velocity(fine, anchors[i]);
    for (int k = 0; k < joints; ++k) {
      const double norm = v.segment<3>(3 * k).norm();
      tangent.row(i).segment<3>(3 * k) =
          norm > 1e-6 ? (v.segment<3>(3 * k) / norm).eval() : Eigen::RowVector3d::Zero();
    }
    const double h = i > 0 ? anchors[i] - anchors[i - 1] : anchors[1] - anchors[0];
    const double h_out = i + 1 < m ? anchors[i + 1] - anchors[i] : h;
    out.in_handles.row(i) = out.anchors.row(i) - (h / 3.0) * v;
    out.out_handles.row(i) = out.anchors.row(i) + (h_out / 3.0) * v;
  }
  for (int i = 0; i + 1 < m; ++i) {
    const double h = anchors[i + 1] - anchors[i];
    const int q = std::max(4, static_cast<int>(4 * h));
    Eigen::VectorXd taus(q + 1);
    for (int s = 0; s <= q; ++s) taus[s] = anchors[i] + h * s / q;
    const Trajectory y = bml::capture::evaluate(fine, taus);
    for (int k = 0; k < joints; ++k) {
      const Eigen::Vector3d d1 = tangent.row(i).segment<3>(3 * k);
      const Eigen::Vector3d d2 = tangent.row(i + 1).segment<3>(3 * k);
      const Eigen::Vector3d j0 = out.anchors.row(i).segment<3>(3 * k);
      const Eigen::Vector3d j1 = out.anchors.row(i + 1).segment<3>(3 * k);
      Eigen::MatrixXd a(3 * (q + 1), 2);
      Eigen::VectorXd r(3 * (q + 1));
      for (int s = 0; s <= q; ++s) {
        const Eigen::Vector4d b = bml::capture::bernstein(static_cast<double>(s) / q);
        a.block<3, 1>(3 * s, 0) = b[1] * d1;
        a.block<3, 1>(3 * s, 1) = -b[2] * d2;
        r.segment<3>(3 * s) =
            y.row(s).segment<3>(3 * k).transpose() - (b[0] + b[1]) * j0 - (b[2] + b[3]) * j1;
      }
      const Eigen::Vector2d arms = a.householderQr().solve(r);
      out.out_handles.row(i).segment<3>(3 * k) = (j0 + arms[0] * d1).transpose();
      out.in_handles.row(i + 1).segment<3>(3 * k) = (j1 - arms[1] * d2).transpose();
    }
  }
  return out;
}

double max_difference(const BezierChain& a, const BezierChain& b) {
  return std::max({(a.anchors - b.anchors).cwiseAbs().maxCoeff(),
                   (a.in_handles - b.in_handles).cwiseAbs().maxCoeff(),
                   (a.out_handles - b.out_handles).cwiseAbs().maxCoeff()});
}

void time_levels(bml::bench::Report& report, uint64_t seed) {
  bml::capture::SyntheticMotionOptions motion;
  motion.frames = 32;
  motion.joints = 24;
  const Trajectory window = bml::capture::synthetic_motion(motion, seed, 0);
  const bml::capture::LevelBuilder builder(bml::capture::LevelSchedule{});
  std::vector<std::vector<int>> anchors;
  for (int l = 0; l < builder.levels(); ++l) anchors.push_back(builder.anchor_frames(l));

  volatile double sink = 0.0;
  const double t_ours = bml::bench::seconds_per_call("fit + TAD (Thomas, closed form)", [&] {
    const std::vector<BezierChain> chains = builder.chains(window);
    sink = chains[0].out_handles(0, 0);
  });
  const auto reference = [&] {
    const BezierChain fine = dense_fine_chain(window);
    std::vector<BezierChain> chains;
    for (int l = 0; l < builder.levels(); ++l) {
      chains.push_back(builder.schedule().strides[l] == 1 ? fine : dense_tad(fine, anchors[l]));
    }
    return chains;
  };
  const double t_ref = bml::bench::seconds_per_call("dense LU + per-segment QR",
                                                    [&] { sink = reference()[0].out_handles(0, 0); });
  report.compare("fit + TAD, levels {4,2,1}, one 32x24 window, 1 core", t_ours * 1e6,
                 "dense Eigen LU + QR per segment and joint", t_ref * 1e6, "us", false, "goal <= 20 us");

  // Both paths solve the same least-squares problems.
  const std::vector<BezierChain> ours = builder.chains(window), ref = reference();
  double worst = 0.0;
  for (size_t l = 0; l < ours.size(); ++l) worst = std::max(worst, max_difference(ours[l], ref[l]));
  report.add("max |ours - reference| over all control points", worst, "m");

  // Resample between consecutive levels as the precomputed linear map.
  const BezierChain coarse = ours[0];
  const double t_resample = bml::bench::seconds_per_call("resample 8 -> 16", [&] {
    sink = bml::capture::resample(coarse, builder.resample_to_next(0), builder.knots(1)).anchors(0, 0);
  });
  report.add("resample level 8 -> 16 (Eigen W, 24 joints)", t_resample * 1e6, "us");
}

// The clips of every --motion: seeded synthetic trajectories, the procedural library, or BVH
// files (at --fps if given).
std::vector<bml::capture::MotionClip> load_clips(const Options& o) {
  std::vector<bml::capture::MotionClip> clips;
  for (const std::string& motion : o.motion) {
    bml::eval::MotionSpec spec;
    spec.clips = o.clips;
    spec.frames = o.frames;
    spec.fps = o.fps;
    if (motion == "synthetic" || motion == "procedural") {
      spec.source = motion;
    } else {
      spec.source = "bvh";
      spec.file.text = motion;
      spec.file.resolved = motion;
      if (!std::filesystem::exists(spec.file.resolved)) {
        throw bml::InputError(motion +
                              ": motion file not found (use 'synthetic', 'procedural' or .bvh files)");
      }
    }
    for (auto& clip : bml::eval::load_joint_clips(spec, o.seed)) {
      if (o.fps > 0.0 && clip.fps != o.fps) clip = bml::capture::retime(clip, o.fps);
      clips.push_back(std::move(clip));
    }
  }
  return clips;
}

void run(const Options& o) {
  bml::bench::Report report("repr");
  time_levels(report, o.seed);

  const auto clips = load_clips(o);
  bml::capture::StudyOptions study;
  study.window = o.window;
  const std::vector<bml::capture::StudyRow> rows = bml::capture::run_compression_study(clips, study);
  for (const auto& r : rows) {
    report.add("jpe " + r.representation + " r=" + fmt::format("{:g}", r.fraction) + " " +
                   bml::capture::budget_name(r.budget),
               r.jpe_mm, "mm", fmt::format("{} stored points, {} windows", r.stored_points, r.windows));
  }
  report.print(std::cout);
  std::cout << "\nCompression study (" << fmt::format("{}", fmt::join(o.motion, " ")) << ", " << clips.size()
            << " clips, window " << o.window << "):\n\n"
            << bml::capture::study_markdown(rows);
  if (!o.out.empty()) bml::capture::write_study(rows, o.out);

  if (!o.json.empty()) {
    // The report's figures plus one row per study result.
    nlohmann::json doc;
    doc["suite"] = report.suite();
    doc["figures"] = nlohmann::json::array();
    for (const auto& f : report.figures()) {
      nlohmann::json j = {{"name", f.name}, {"value", f.value}, {"unit", f.unit}, {"note", f.note}};
      if (f.reference) {
        j["reference_name"] = f.reference_name;
        j["reference"] = *f.reference;
        j["ratio"] = *f.ratio;
      }
      doc["figures"].push_back(j);
    }
    doc["rows"] = nlohmann::json::array();
    for (const auto& r : rows) {
      doc["rows"].push_back({{"representation", r.representation},
                             {"fraction", r.fraction},
                             {"budget", bml::capture::budget_name(r.budget)},
                             {"jpe_mm", r.jpe_mm},
                             {"accel_mm_frame2", r.accel_mm_frame2},
                             {"units", r.units},
                             {"stored_points", r.stored_points},
                             {"windows", r.windows}});
    }
    bml::write_file_atomic(o.json, doc.dump(2) + "\n");
  }
}

void setup(CLI::App& bench) {
  auto o = std::make_shared<Options>();
  CLI::App* sub =
      bench.add_subcommand("repr",
                           "Motion representation: fit + TAD timing (vs dense Eigen least squares) and the "
                           "compression study (Bezier+TAD, linear, DCT, B-spline)");
  sub->add_option("--motion", o->motion, "'synthetic', 'procedural' and/or .bvh files")
      ->capture_default_str();
  sub->add_option("--fps", o->fps, "Resample the motion to this rate (0 = native)");
  sub->add_option("--clips", o->clips, "Synthetic clips")->check(CLI::Range(1, 10000))->capture_default_str();
  sub->add_option("--frames", o->frames, "Frames per synthetic clip")
      ->check(CLI::Range(32, 100000))
      ->capture_default_str();
  sub->add_option("--window", o->window, "Frames per non-overlapping window")
      ->check(CLI::Range(4, 1024))
      ->capture_default_str();
  sub->add_option("--seed", o->seed, "Seed of the synthetic motion")->capture_default_str();
  sub->add_option("--out", o->out, "Write STEM.csv, STEM.md and STEM.png of the study");
  sub->add_option("--json", o->json, "Write the figures and one row per study result as JSON");
  sub->callback([o] { run(*o); });
}

BML_CLI_COMMAND("bench", 10, setup);

}  // namespace
