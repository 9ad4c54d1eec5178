// `bmlicap train`, `bmlicap infer` and `bmlicap pretrain`: the BMLiCap networks on generated
// datasets (capture_torch/trainer.hpp).
#include <cstdio>

#include "bml/capture/train_config.hpp"
#include "bml/capture_torch/trainer.hpp"
#include "bml/core/config.hpp"
#include "bml/core/error.hpp"
#include "command.hpp"

namespace {

namespace ct = bml::capture_torch;

struct TrainOptions {
  std::string config, data, out, master = "127.0.0.1:29500";
  std::vector<std::string> overrides;
  bool resume = false;
  int world_size = 1, rank = 0, epochs = 0;
};

// The training config: defaults, then the file (when given), then --set overrides.
bml::capture::TrainConfig load_config(const std::string& file, const std::vector<std::string>& overrides) {
  bml::capture::TrainConfig c;
  if (file.empty()) {
    bml::cfg::Node root = bml::cfg::parse("{}", "<defaults>");
    for (const auto& o : overrides) bml::cfg::apply_override(root, o);
    bml::cfg::read(root, c);
  } else {
    bml::cfg::load(file, overrides, c);
  }
  return c;
}

void train(const TrainOptions& o) {
  bml::capture::TrainConfig c = load_config(o.config, o.overrides);
  if (o.epochs > 0) c.epochs = o.epochs;
  ct::TrainRun run;
  run.data = o.data;
  run.out = o.out;
  run.resume = o.resume;
  run.threads = bml::cli::thread_count();
  run.world_size = o.world_size;
  run.rank = o.rank;
  run.master = o.master;
  const ct::TrainSummary s = ct::train(c, run);
  if (o.rank != 0) return;
  std::printf("train: %s model, %lld parameters, %zu training / %zu validation windows\n", c.model.c_str(),
              static_cast<long long>(s.parameters), s.train_windows, s.val_windows);
  if (!s.history.empty()) {
    const auto& last = s.history.back();
    std::printf(
        "train: epoch %d: val MPJPE %.1f mm (FK %.1f mm, PA %.1f mm); best %.1f mm (select_best: %s); "
        "mean-pose baseline %.1f mm\n",
        last.epoch, last.val_mpjpe_mm, last.val_mpjpe_fk_mm, last.val_pa_mpjpe_mm, s.best_val_mpjpe_mm,
        c.select_best.c_str(), s.mean_pose_mpjpe_mm);
  }
  std::printf("train: checkpoints %s, %s; metrics %s\n", s.best.c_str(), s.last.c_str(),
              (run.out / "metrics.csv").c_str());
}

struct InferOptions {
  std::string data, checkpoint, out, split = "val";
  int refine_steps = 0;
  int stride = 0;
  std::string blend;
  std::string flip;
};

void infer(const InferOptions& o) {
  ct::InferRun run;
  run.data = o.data;
  run.checkpoint = o.checkpoint;
  run.out = o.out;
  run.split = o.split;
  run.threads = bml::cli::thread_count();
  run.refine_steps = o.refine_steps;
  run.stride = o.stride;
  run.blend = o.blend;
  if (!o.flip.empty()) run.flip = o.flip == "on" ? 1 : 0;
  const ct::InferSummary s = ct::infer(run);
  std::printf("infer: %d sequences, %ld frames in %.2f s (%.1f frames/s) -> %s\n", s.sequences, s.frames,
              s.seconds, s.frames_per_second(), o.out.c_str());
}

struct PretrainOptions {
  std::string config, data, out;
  std::vector<std::string> overrides;
};

void pretrain(const PretrainOptions& o) {
  const bml::capture::TrainConfig c = load_config(o.config, o.overrides);
  ct::PretrainRun run;
  run.data = o.data;
  run.out = o.out;
  run.threads = bml::cli::thread_count();
  const ct::PretrainSummary s = ct::pretrain(c, run);
  std::printf(
      "pretrain: %zu training / %zu validation frames; val part accuracy %.1f%%, joints %.1f mm -> %s\n",
      s.train_frames, s.val_frames, 100 * s.val_part_accuracy, s.val_joint_mm, s.encoder.c_str());
}

void setup(CLI::App& app) {
  auto t = std::make_shared<TrainOptions>();
  CLI::App* cmd = app.add_subcommand(
      "train",
      "Train BMLiCap on a generated dataset: validation each epoch, atomic checkpoints (last.pt, best.pt), "
      "metrics.jsonl/csv; --resume continues exactly after a kill; --world-size/--rank/--master run "
      "data-parallel over c10d Gloo");
  cmd->add_option("--config", t->config, "Training config (YAML; keys: bmlicap inspect config --schema)");
  cmd->add_option("--data", t->data, "Dataset directory (bmlicap generate)")->required();
  cmd->add_option("--out", t->out, "Output directory for checkpoints and logs")->required();
  cmd->add_option("--set", t->overrides, "Override a config value: key=value (repeatable)");
  cmd->add_option("--epochs", t->epochs, "Epochs (overrides the config)");
  cmd->add_flag("--resume", t->resume, "Continue from --out/last.pt");
  cmd->add_option("--world-size", t->world_size, "Processes in the data-parallel group")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  cmd->add_option("--rank", t->rank, "Rank of this process")->capture_default_str();
  cmd->add_option("--master", t->master, "host:port of rank 0's rendezvous store")->capture_default_str();
  cmd->callback([t] { train(*t); });

  auto i = std::make_shared<InferOptions>();
  CLI::App* inf = app.add_subcommand(
      "infer",
      "Run a trained model over a dataset split with overlapping sliding windows; writes one npz per "
      "sequence in the SMPL convention (poses, trans, betas, joints, joints_fk)");
  inf->add_option("--data", i->data, "Dataset directory")->required();
  inf->add_option("--checkpoint", i->checkpoint, "best.pt or last.pt of bmlicap train")->required();
  inf->add_option("--out", i->out, "Output directory for predictions")->required();
  inf->add_option("--split", i->split, "train, val or all")->capture_default_str();
  inf->add_option("--refine-steps", i->refine_steps, "TMT+MMA passes (0 = the checkpoint's)");
  inf->add_option("--stride", i->stride, "Frames between window starts (0 = the checkpoint's infer_stride)")
      ->check(CLI::Range(0, 1024));
  inf->add_option("--blend", i->blend, "Frames in several windows: central or mean (default: the checkpoint's)")
      ->check(CLI::IsMember({"central", "mean"}));
  inf->add_option("--flip", i->flip, "Flip test, on or off (default: the checkpoint's infer_flip)")
      ->check(CLI::IsMember({"on", "off"}));
  inf->callback([i] { infer(*i); });

  auto p = std::make_shared<PretrainOptions>();
  CLI::App* pre = app.add_subcommand(
      "pretrain",
      "Pre-train the PointNet++ encoder on the dataset's single-frame human instances (per-point body "
      "part + joint regression); writes encoder.pt for the training config's `encoder:`");
  pre->add_option("--config", p->config, "Training config (YAML)");
  pre->add_option("--data", p->data, "Dataset directory")->required();
  pre->add_option("--out", p->out, "Output directory")->required();
  pre->add_option("--set", p->overrides, "Override a config value: key=value (repeatable)");
  pre->callback([p] { pretrain(*p); });
}

BML_CLI_COMMAND("", 30, setup);

}  // namespace
