#include "bml/eval/evaluate.hpp"

#include <fmt/format.h>

#include <bml/core/npy.hpp>
#include <nlohmann/json.hpp>

#include "bml/core/error.hpp"
#include "vertex_error.hpp"

namespace bml::eval {

JointSequence load_npz_joints(const std::filesystem::path& file) {
  const npy::Archive archive = npy::load_npz(file);
  const npy::Array& joints = npy::require(archive, "joints", file.string());
  joints.require_shape({-1, 24, 3});
  const std::vector<double> data = joints.as_double(npy::Finite::kRequire);
  JointSequence seq(static_cast<Eigen::Index>(joints.shape[0]), 72);
  std::copy(data.begin(), data.end(), seq.data());
  return seq;
}

MetricReport evaluate_npz(const std::filesystem::path& pred, const std::filesystem::path& gt,
                          const MetricOptions& options) {
  JointSequence p = load_npz_joints(pred), g = load_npz_joints(gt);
  if (p.rows() != g.rows())
    throw InputError(pred.string() + ": joints: " + std::to_string(p.rows()) + " frames, but " + gt.string() +
                     " has " + std::to_string(g.rows()));
  const auto pp = load_npz_poses(pred, p.rows()), gp = load_npz_poses(gt, g.rows());
  const bool from_pose = score_pose_joints(options, pp.has_value(), gp.has_value(), pred.string());
  if (from_pose) {
    p = pose_joints(*pp, options.betas == "pred" ? pp->betas : gp->betas, options, "open");
    g = pose_joints(*gp, gp->betas, options, "open");
  }
  MetricReport r = evaluate_joints(p, g, options);
  r.joints_from = from_pose ? "pose" : "joints";
  // MPVPE when both sides carry poses.
  if (pp && gp) r.mpvpe_mm = vertex_errors_mm(*pp, *gp, options, "open").mean();
  return r;
}

std::string metrics_json(const MetricReport& r, const MetricOptions& o) {
  nlohmann::json j;
  j["switches"] = {{"joint_set", o.joint_set},
                   {"joints_from", r.joints_from},
                   {"root_align", o.root_align},
                   {"fps", o.fps},
                   {"pck_thresholds", o.pck_thresholds},
                   {"torso_m", kTorsoLength},
                   {"accel_mode", "lidarcap"},
                   {"bootstrap_samples", o.bootstrap_samples},
                   {"mpvpe_body", o.body.empty() ? "default" : o.body},
                   {"mpvpe_betas", o.betas}};
  j["frames"] = r.frames;
  j["joints"] = r.joints;
  j["mpjpe_mm"] = r.mpjpe_mm;
  j["mpjpe_ci95_mm"] = {r.mpjpe_ci.low, r.mpjpe_ci.high};
  j["pa_mpjpe_mm"] = r.pa_mpjpe_mm;
  j["pa_mpjpe_ci95_mm"] = {r.pa_mpjpe_ci.low, r.pa_mpjpe_ci.high};
  j["mpvpe_mm"] = r.mpvpe_mm >= 0 ? nlohmann::json(r.mpvpe_mm) : nlohmann::json();
  for (size_t i = 0; i < r.pck.size(); ++i) j[fmt::format("pck@{}", o.pck_thresholds[i])] = r.pck[i];
  j["accel_mm_frame2"] = r.accel_mm_frame2;
  j["accel_m_s2"] = r.accel_m_s2;
  j["jitter_100m_s3"] = r.jitter;
  j["per_joint_mm"] =
      std::vector<double>(r.per_joint_mm.data(), r.per_joint_mm.data() + r.per_joint_mm.size());
  return j.dump(2) + "\n";
}

std::string metrics_text(const MetricReport& r, const MetricOptions& o) {
  std::string s =
      fmt::format("frames {}  joints {} ({} from {}, root {})\n", r.frames, r.joints, o.joint_set, r.joints_from,
                  o.root_align);
  s += fmt::format("MPJPE      {:8.2f} mm  (95% CI {:.2f}-{:.2f})\n", r.mpjpe_mm, r.mpjpe_ci.low,
                   r.mpjpe_ci.high);
  s += fmt::format("PA-MPJPE   {:8.2f} mm  (95% CI {:.2f}-{:.2f})\n", r.pa_mpjpe_mm, r.pa_mpjpe_ci.low,
                   r.pa_mpjpe_ci.high);
  if (r.mpvpe_mm >= 0) s += fmt::format("MPVPE      {:8.2f} mm  (pose only, {} betas)\n", r.mpvpe_mm, o.betas);
  for (size_t i = 0; i < r.pck.size(); ++i)
    s += fmt::format("PCK@{:<6} {:8.3f}\n", o.pck_thresholds[i], r.pck[i]);
  s += fmt::format("Accel      {:8.2f} mm/frame^2  ({:.3f} m/s^2 at {} fps)\n", r.accel_mm_frame2,
                   r.accel_m_s2, o.fps);
  s += fmt::format("Jitter     {:8.3f} x100 m/s^3\n", r.jitter);
  return s;
}

}  // namespace bml::eval
