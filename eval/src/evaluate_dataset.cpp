// Scoring `bmlicap infer` predictions against a generated dataset, with the mean-pose baseline
// and the error per occlusion level.
#include <fmt/format.h>

#include <algorithm>
#include <bml/core/error.hpp>
#include <bml/core/files.hpp>
#include <bml/core/npy.hpp>
#include <cmath>
#include <optional>
#include <nlohmann/json.hpp>

#include "bml/eval/evaluate.hpp"
#include "vertex_error.hpp"

namespace bml::eval {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// Sequence names of a split from the dataset's manifest.
std::vector<std::string> split_sequences(const fs::path& data, const std::string& split) {
  const fs::path file = data / "manifest.json";
  if (!fs::exists(file)) throw InputError(file.string() + ": no manifest (not a finished bmlicap dataset)");
  std::vector<std::string> names;
  try {
    const json splits = json::parse(read_file(file)).at("metadata").at("splits");
    for (const char* key : {"train", "val"})
      if (split == "all" || split == key)
        for (const auto& n : splits.at(key)) names.push_back(n.get<std::string>());
  } catch (const json::exception& e) {
    throw InputError(file.string() + ": metadata.splits: " + e.what());
  }
  if (split != "all" && split != "train" && split != "val")
    throw InputError("--split: expected train, val or all, got '" + split + "'");
  std::sort(names.begin(), names.end());
  return names;
}

JointSequence stack(const std::vector<JointSequence>& parts) {
  Eigen::Index rows = 0;
  for (const auto& p : parts) rows += p.rows();
  JointSequence out(rows, 72);
  Eigen::Index at = 0;
  for (const auto& p : parts) {
    out.middleRows(at, p.rows()) = p;
    at += p.rows();
  }
  return out;
}

// The mean root-aligned pose of the training split's ground truth (1 x 72): its joints, or the
// joints of its poses through the body.
JointSequence mean_training_pose(const fs::path& data, bool from_pose, const MetricOptions& options,
                                 const std::string& body) {
  JointSequence sum = JointSequence::Zero(1, 72);
  long n = 0;
  for (const auto& name : split_sequences(data, "train")) {
    const fs::path file = data / name / "motion.npz";
    JointSequence g = load_npz_joints(file);
    if (from_pose) {
      const auto gp = load_npz_poses(file, g.rows());
      if (!gp) throw InputError(file.string() + ": joints_from pose needs poses [F, 72] in the training data");
      g = pose_joints(*gp, gp->betas, options, body);
    }
    for (Eigen::Index f = 0; f < g.rows(); ++f, ++n)
      for (int k = 0; k < 72; ++k) sum(0, k) += g(f, k) - g(f, k % 3);
  }
  return n ? JointSequence(sum / static_cast<double>(n)) : sum;
}

}  // namespace

DatasetEvaluation evaluate_dataset(const fs::path& pred_dir, const fs::path& data, const std::string& split,
                                   const MetricOptions& options, const fs::path& mean_pose_data) {
  const std::vector<std::string> names = split_sequences(data, split);
  if (names.empty()) throw InputError(data.string() + ": the " + split + " split has no sequences");
  const std::string body = dataset_body(data);
  // Every sequence's joints and poses first: joints come from poses only if every one has them.
  struct Sequence {
    JointSequence p, g;
    std::optional<PoseTrack> pp, gp;
  };
  std::vector<Sequence> seqs;
  bool poses_pred = true, poses_gt = true;
  for (const auto& name : names) {
    const fs::path pf = pred_dir / (name + ".npz"), gf = data / name / "motion.npz";
    if (!fs::exists(pf)) throw InputError(pf.string() + ": no prediction for " + name);
    Sequence s{load_npz_joints(pf), load_npz_joints(gf), {}, {}};
    if (s.p.rows() != s.g.rows())
      throw InputError(pf.string() + ": " + std::to_string(s.p.rows()) + " frames, but the dataset has " +
                       std::to_string(s.g.rows()));
    s.pp = load_npz_poses(pf, s.p.rows());
    s.gp = load_npz_poses(gf, s.g.rows());
    poses_pred = poses_pred && s.pp;
    poses_gt = poses_gt && s.gp;
    seqs.push_back(std::move(s));
  }
  const bool from_pose = score_pose_joints(options, poses_pred, poses_gt, pred_dir.string());
  const JointSequence mean =
      mean_training_pose(mean_pose_data.empty() ? data : mean_pose_data, from_pose, options, body);
  std::vector<JointSequence> preds, gts, baseline;
  std::vector<double> occlusion;
  DatasetEvaluation e;
  // MPVPE over every frame, while every sequence has poses on both sides.
  double vertex_sum = 0;
  long vertex_frames = 0;
  const bool vertices = poses_pred && poses_gt;
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string& name = names[i];
    Sequence& s = seqs[i];
    if (from_pose) {
      s.p = pose_joints(*s.pp, options.betas == "pred" ? s.pp->betas : s.gp->betas, options, body);
      s.g = pose_joints(*s.gp, s.gp->betas, options, body);
    }
    const JointSequence& p = s.p;
    const JointSequence& g = s.g;
    // The baseline puts the mean pose at the true pelvis.
    JointSequence b(g.rows(), 72);
    for (Eigen::Index f = 0; f < g.rows(); ++f)
      for (int k = 0; k < 72; ++k) b(f, k) = mean(0, k) + g(f, k % 3);
    const npy::Archive motion = npy::load_npz(data / name / "motion.npz");
    const std::vector<double> occ = npy::require(motion, "occlusion", name).as_double(npy::Finite::kAllow);
    occlusion.insert(occlusion.end(), occ.begin(), occ.end());
    MetricOptions quick = options;
    quick.bootstrap_samples = 0;
    e.per_sequence_mpjpe_mm.emplace_back(name, evaluate_joints(p, g, quick).mpjpe_mm);
    if (vertices) {
      vertex_sum += vertex_errors_mm(*s.pp, *s.gp, options, body).sum();
      vertex_frames += static_cast<long>(g.rows());
    }
    preds.push_back(p);
    gts.push_back(g);
    baseline.push_back(b);
  }
  const JointSequence p = stack(preds), g = stack(gts);
  e.all = evaluate_joints(p, g, options);
  if (vertices && vertex_frames) e.all.mpvpe_mm = vertex_sum / static_cast<double>(vertex_frames);
  e.mean_pose = evaluate_joints(stack(baseline), g, options);
  e.all.joints_from = e.mean_pose.joints_from = from_pose ? "pose" : "joints";
  e.frames = static_cast<long>(p.rows());
  // MPJPE per occlusion bin of width 0.1 (frames whose ratio is in (edge - 0.1, edge]).
  for (int bin = 0; bin < 10; ++bin) {
    double sum = 0;
    long n = 0;
    for (Eigen::Index f = 0; f < p.rows(); ++f) {
      const double o = occlusion[static_cast<size_t>(f)];
      if (std::min(9, static_cast<int>(std::floor(o * 10))) != bin) continue;
      sum += e.all.per_frame_mm[f];
      ++n;
    }
    if (n) e.occlusion_mpjpe_mm.emplace_back(0.1 * (bin + 1), sum / static_cast<double>(n));
  }
  return e;
}

std::string dataset_evaluation_json(const DatasetEvaluation& e, const MetricOptions& options) {
  json j;
  j["prediction"] = json::parse(metrics_json(e.all, options));
  j["baseline_mean_pose"] = json::parse(metrics_json(e.mean_pose, options));
  j["frames"] = e.frames;
  j["per_sequence_mpjpe_mm"] = json::object();
  for (const auto& [name, v] : e.per_sequence_mpjpe_mm) j["per_sequence_mpjpe_mm"][name] = v;
  j["mpjpe_by_occlusion_mm"] = json::array();
  for (const auto& [edge, v] : e.occlusion_mpjpe_mm)
    j["mpjpe_by_occlusion_mm"].push_back({{"occlusion_max", edge}, {"mpjpe_mm", v}});
  return j.dump(2) + "\n";
}

std::string dataset_evaluation_text(const DatasetEvaluation& e, const MetricOptions& options) {
  std::string s = fmt::format("{} frames of {} sequences\n", e.frames, e.per_sequence_mpjpe_mm.size());
  s += "prediction:\n" + metrics_text(e.all, options);
  s += fmt::format("baseline (mean training pose at the true pelvis): MPJPE {:.2f} mm, PA-MPJPE {:.2f} mm\n",
                   e.mean_pose.mpjpe_mm, e.mean_pose.pa_mpjpe_mm);
  for (const auto& [edge, v] : e.occlusion_mpjpe_mm)
    s += fmt::format("occlusion <= {:.1f}: MPJPE {:.2f} mm\n", edge, v);
  return s;
}

}  // namespace bml::eval
