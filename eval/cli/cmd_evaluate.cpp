// `bmlicap evaluate --pred P.npz --gt G.npz` or `--pred DIR --data DATASET`: score predictions.
#include <cstdio>

#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "bml/eval/evaluate.hpp"
#include "command.hpp"

namespace {

struct Options {
  std::string pred, gt, data, split = "val", json;
  bml::eval::MetricOptions metrics;
};

void setup(CLI::App& app) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "evaluate",
      "Score predictions (SMPL-convention .npz with joints [T,24,3]) against ground truth: MPJPE, PA-MPJPE, "
      "PCK, acceleration error (mm/frame^2 and m/s^2), jitter, per-joint errors, bootstrap 95% intervals. "
      "With --data, --pred is a directory of bmlicap infer outputs scored against a generated dataset's "
      "split, beside a mean-pose baseline and per occlusion level");
  cmd->add_option("--pred", o->pred, "Predictions .npz (joints [T,24,3]), or a directory with --data")
      ->required();
  auto* gt = cmd->add_option("--gt", o->gt, "Ground truth .npz in the same convention");
  auto* data = cmd->add_option("--data", o->data, "Generated dataset whose split --pred covers");
  gt->excludes(data);
  cmd->add_option("--split", o->split, "Split scored with --data: train, val or all")->capture_default_str();
  cmd->add_option("--json", o->json, "Write every metric and switch as JSON to FILE");
  cmd->add_option("--joint-set", o->metrics.joint_set, "smpl24 or smpl15")
      ->check(CLI::IsMember({"smpl24", "smpl15"}))
      ->capture_default_str();
  cmd->add_option("--root-align", o->metrics.root_align, "joint0, hips_mean or none")
      ->check(CLI::IsMember({"joint0", "hips_mean", "none"}))
      ->capture_default_str();
  cmd->add_option("--fps", o->metrics.fps, "Frame rate for SI acceleration and jitter")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--bootstrap", o->metrics.bootstrap_samples, "Bootstrap resamples (0 = none)")
      ->capture_default_str();
  cmd->add_option("--body", o->metrics.body,
                  "Body model of MPVPE's meshes: open, an SMPL .npz or a MakeHuman folder (default: the dataset's "
                  "subject body, or open)");
  cmd->add_option("--betas", o->metrics.betas, "Shape of the predicted mesh for MPVPE: gt (pose only) or pred")
      ->check(CLI::IsMember({"gt", "pred"}))
      ->capture_default_str();
  cmd->add_option("--joints-from", o->metrics.joints_from,
                  "Joints scored: joints (the files'), pose (both sides' poses through the body at zero "
                  "translation, as LiDARCap scores), or auto (pose when both sides carry poses)")
      ->check(CLI::IsMember({"auto", "joints", "pose"}))
      ->capture_default_str();
  cmd->callback([o] {
    if (!o->data.empty()) {
      const auto e = bml::eval::evaluate_dataset(o->pred, o->data, o->split, o->metrics);
      std::fputs(bml::eval::dataset_evaluation_text(e, o->metrics).c_str(), stdout);
      if (!o->json.empty())
        bml::write_file_atomic(o->json, bml::eval::dataset_evaluation_json(e, o->metrics));
      return;
    }
    if (o->gt.empty()) throw bml::InputError("evaluate: give --gt FILE or --data DIR");
    const auto report = bml::eval::evaluate_npz(o->pred, o->gt, o->metrics);
    std::fputs(bml::eval::metrics_text(report, o->metrics).c_str(), stdout);
    if (!o->json.empty()) bml::write_file_atomic(o->json, bml::eval::metrics_json(report, o->metrics));
  });
}

BML_CLI_COMMAND("", 60, setup);

}  // namespace
