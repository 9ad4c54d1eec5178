#include "bml/capture_torch/trainer.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <algorithm>
#include <bml/bodies/body_model.hpp>
#include <bml/bodies/frames.hpp>
#include <bml/bodies_torch/torch_body.hpp>
#include <bml/capture/window_augment.hpp>
#include <bml/capture/window_cache.hpp>
#include <bml/core/error.hpp>
#include <bml/core/files.hpp>
#include <bml/core/limits.hpp>
#include <bml/core/npy.hpp>
#include <bml/core/progress.hpp>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include "bml/capture_torch/bmlicap_model.hpp"
#include "bml/capture_torch/checkpoint.hpp"
#include "capture_net.hpp"
#include "bml/capture_torch/distributed.hpp"
#include "bml/capture_torch/loss.hpp"
#include "bml/capture_torch/mirror.hpp"
#include "bml/capture_torch/stgcn.hpp"
#include "training_common.hpp"

namespace bml::capture_torch {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

struct Validation {
  double mpjpe_mm = 0, mpjpe_fk_mm = 0, pa_mpjpe_mm = 0, mean_pose_mm = 0;
  double frames = 0;
};

// The window indices as a LibTorch index tensor on device.
torch::Tensor index_tensor(const std::vector<size_t>& idx, torch::Device device) {
  std::vector<int64_t> v(idx.begin(), idx.end());
  return torch::tensor(v, torch::kLong).to(device);
}

// The reflections (B, T, 3, 3) of the cache's windows idx (mirror.hpp).
torch::Tensor reflections_of(const capture::WindowCache& cache, const std::vector<size_t>& idx) {
  std::vector<const capture::Window*> picked;
  for (size_t i : idx) picked.push_back(&cache.windows()[i]);
  return frame_reflections(picked);
}

// The fixed encoder's features (W, T, F) of every window of the cache, or of its mirror image
// (eval mode, no gradient).
torch::Tensor encoded_windows(const CaptureNet& model, const capture::WindowCache& cache, int batch,
                              torch::Device device, bool mirrored = false) {
  torch::NoGradGuard no_grad;
  model.encoder()->eval();
  std::vector<torch::Tensor> parts;
  for (size_t b0 = 0; b0 < cache.size(); b0 += static_cast<size_t>(batch)) {
    std::vector<size_t> idx;
    for (size_t i = b0; i < std::min(cache.size(), b0 + static_cast<size_t>(batch)); ++i) idx.push_back(i);
    torch::Tensor points = tensors(cache.batch(idx), device).points;
    if (mirrored) points = mirror_points(points, reflections_of(cache, idx).to(device));
    parts.push_back(model.encode(points));
  }
  return torch::cat(parts, 0);
}

// The network's output for the windows idx of a batch: from their cached features when the
// encoder is fixed, else from their points.
BmlicapOutput run_model(const CaptureNet& model, const BatchTensors& t, const torch::Tensor& features,
                        const std::vector<size_t>& idx) {
  if (!features.defined()) return model.forward(t.points);
  return model.forward_features(features.index_select(0, index_tensor(idx, features.device())));
}

// The windows of the batch whose flag is set replaced by their mirror images: inputs and targets.
void mirror_flagged(BatchTensors& t, const std::vector<uint8_t>& flags, const torch::Tensor& reflections) {
  std::vector<int64_t> f(flags.begin(), flags.end());
  const auto flagged = torch::tensor(f, torch::kLong).to(t.points.device()).gt(0);
  const auto pick = [&](const torch::Tensor& mirrored, const torch::Tensor& x) {
    std::vector<int64_t> shape(static_cast<size_t>(x.dim()), 1);
    shape[0] = x.size(0);
    return torch::where(flagged.view(shape), mirrored, x);
  };
  const auto s = reflections.to(t.points.device());
  t.points = pick(mirror_points(t.points, s), t.points);
  t.joints = pick(mirror_joints(t.joints, s), t.joints);
  t.rotmats = pick(mirror_rotmats(t.rotmats, s), t.rotmats);
  for (auto& l : t.levels) l = pick(mirror_levels(l, s), l);
}

// The windows idx, each turned about the sensor by its yaw of this epoch.
capture::Batch turned_batch(const capture::WindowCache& cache, const std::vector<size_t>& idx,
                            const capture::LevelBuilder& levels, uint64_t seed, int epoch) {
  std::vector<capture::Window> turned(idx.size());
  std::vector<size_t> order(idx.size());
  for (size_t k = 0; k < idx.size(); ++k) {
    const double yaw = capture::augment_yaw(seed, static_cast<uint64_t>(epoch), idx[k]);
    turned[k] = capture::turned_about_sensor(cache.windows()[idx[k]], yaw, levels);
    order[k] = k;
  }
  return capture::assemble_batch(turned, order);
}

// Validation metrics over every real (not padded) frame of the cache.
Validation validate(const CaptureNet& model, const bodies::TorchBody& body, const capture::WindowCache& cache,
                    int batch, const torch::Tensor& mean_pose, const torch::Tensor& features,
                    torch::Device device) {
  torch::NoGradGuard no_grad;
  model.module().eval();
  Validation v;
  double sum = 0, sum_fk = 0, sum_pa = 0, sum_mean = 0;
  for (size_t b0 = 0; b0 < cache.size(); b0 += static_cast<size_t>(batch)) {
    std::vector<size_t> idx;
    for (size_t i = b0; i < std::min(cache.size(), b0 + static_cast<size_t>(batch)); ++i) idx.push_back(i);
    const BatchTensors t = tensors(cache.batch(idx), device);
    const BmlicapOutput out = run_model(model, t, features, idx);
    const int64_t bt = t.rotmats.size(0) * t.rotmats.size(1);
    const auto zero = torch::zeros({bt, body.num_betas()}, t.rotmats.options());
    const auto fk_pred = body.joints(out.rotmats.reshape({bt, 24, 3, 3}), zero);
    const auto fk_gt = body.joints(t.rotmats.reshape({bt, 24, 3, 3}), zero);
    const auto mask = t.frame_mask.reshape({-1});
    const auto frame_mean = [&](const torch::Tensor& e) {
      return (e.reshape({bt, -1}).mean(1) * mask).sum().item<double>();
    };
    sum += frame_mean(root_aligned_errors(out.joints, t.joints));
    sum_fk += frame_mean(root_aligned_errors(fk_pred, fk_gt));
    sum_pa += frame_mean(pa_errors(out.joints, t.joints));
    sum_mean += frame_mean(root_aligned_errors(mean_pose.expand_as(t.joints), t.joints));
    v.frames += mask.sum().item<double>();
  }
  model.module().train();
  if (v.frames > 0) {
    v.mpjpe_mm = 1000 * sum / v.frames;
    v.mpjpe_fk_mm = 1000 * sum_fk / v.frames;
    v.pa_mpjpe_mm = 1000 * sum_pa / v.frames;
    v.mean_pose_mm = 1000 * sum_mean / v.frames;
  }
  return v;
}

// The mean root-aligned training pose (1, 1, K, 3).
torch::Tensor mean_pose(const capture::WindowCache& cache) {
  torch::Tensor sum = torch::zeros({24, 3});
  double n = 0;
  for (size_t i = 0; i < cache.size(); ++i) {
    const BatchTensors t = tensors(cache.batch({i}));
    const auto j = t.joints - t.joints.select(-2, 0).unsqueeze(-2);
    const auto m = t.frame_mask.reshape({-1, 1, 1});
    sum += (j.reshape({-1, 24, 3}) * m).sum(0);
    n += m.sum().item<double>();
  }
  return (sum / std::max(1.0, n)).view({1, 1, 24, 3});
}

double learning_rate(const capture::TrainConfig& c, int64_t step, int64_t total) {
  return scheduled_lr(c.lr, c.schedule, c.warmup_steps, step, total);
}

json record_json(const EpochRecord& r) {
  return {{"epoch", r.epoch},
          {"step", r.step},
          {"lr", r.lr},
          {"loss", r.loss},
          {"loss_motion", r.loss_motion},
          {"loss_theta", r.loss_theta},
          {"loss_fk", r.loss_fk},
          {"val_mpjpe_mm", r.val_mpjpe_mm},
          {"val_mpjpe_fk_mm", r.val_mpjpe_fk_mm},
          {"val_pa_mpjpe_mm", r.val_pa_mpjpe_mm},
          {"seconds", r.seconds}};
}

EpochRecord record_from(const json& j) {
  EpochRecord r;
  r.epoch = j.at("epoch");
  r.step = j.at("step");
  r.lr = j.at("lr");
  r.loss = j.at("loss");
  r.loss_motion = j.at("loss_motion");
  r.loss_theta = j.at("loss_theta");
  r.loss_fk = j.at("loss_fk");
  r.val_mpjpe_mm = j.at("val_mpjpe_mm");
  r.val_mpjpe_fk_mm = j.at("val_mpjpe_fk_mm");
  r.val_pa_mpjpe_mm = j.at("val_pa_mpjpe_mm");
  r.seconds = j.at("seconds");
  return r;
}

// metrics.jsonl and metrics.csv from the whole history, rewritten atomically.
void write_metrics(const fs::path& out, const std::vector<EpochRecord>& history) {
  std::string jsonl, csv =
                         "epoch,step,lr,loss,loss_motion,loss_theta,loss_fk,val_mpjpe_mm,val_mpjpe_fk_mm,"
                         "val_pa_mpjpe_mm,seconds\n";
  for (const auto& r : history) {
    jsonl += record_json(r).dump() + "\n";
    csv += fmt::format("{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.3f},{:.3f},{:.3f},{:.2f}\n", r.epoch,
                       r.step, r.lr, r.loss, r.loss_motion, r.loss_theta, r.loss_fk, r.val_mpjpe_mm,
                       r.val_mpjpe_fk_mm, r.val_pa_mpjpe_mm, r.seconds);
  }
  write_file_atomic(out / "metrics.jsonl", jsonl);
  write_file_atomic(out / "metrics.csv", csv);
}

std::string config_yaml(const capture::TrainConfig& c) {
  // The weights travel in the checkpoint; the encoder file is not needed again.
  capture::TrainConfig copy = c;
  copy.encoder = {};
  return cfg::to_yaml(cfg::write(copy));
}

// The encoder's pre-trained weights, when the config names them.
void load_encoder(const CaptureNet& model, const capture::TrainConfig& c) {
  if (c.encoder.empty()) return;
  auto encoder = model.encoder();
  if (encoder.is_empty())
    throw InputError("train.encoder: the " + c.architecture + " architecture has no PointNet++ encoder to load");
  load_checkpoint(c.encoder.resolved, *encoder, nullptr, true);
}

// A fixed encoder: no gradient, and never run in training mode (its batch-norm statistics stay).
bool fix_encoder(const CaptureNet& model, const capture::TrainConfig& c) {
  if (!c.freeze_encoder) return false;
  auto encoder = model.encoder();
  for (auto& p : encoder->parameters()) p.set_requires_grad(false);
  return true;
}

}  // namespace

TrainSummary train(const capture::TrainConfig& c, const TrainRun& run) {
  capture::validate(c);
  at::set_num_threads(std::max(1, run.threads));
  keep_freed_memory();
  ProcessGroup group(run.world_size, run.rank, run.master);
  const bool lead = run.rank == 0;
  const torch::Device device = resolve_device(run.device);
  fs::create_directories(run.out);

  // Data: training windows (config stride) and non-overlapping validation windows, cached.
  const auto t_load = std::chrono::steady_clock::now();
  const capture::WindowDataset train_set(run.data, capture::window_options(c, c.stride),
                                         capture::Split::kTrain);
  const capture::WindowDataset val_set(run.data, capture::window_options(c, c.window), capture::Split::kVal);
  if (train_set.size() == 0) throw InputError(run.data.string() + ": no training windows in the train split");
  capture::CacheOptions co;
  co.dir = run.out / "cache";
  if (!lead) co.dir.clear();
  const capture::WindowCache train_cache(train_set, co), val_cache(val_set, co);
  const torch::Tensor mean = mean_pose(train_cache).to(device);
  const capture::LevelBuilder levels(train_set.options().levels);
  const size_t usable = train_cache.count_visible(c.min_visible);
  if (usable == 0)
    throw InputError(run.data.string() + ": no training window has " + fmt::format("{:g}", 100 * c.min_visible) +
                     " % of its frames with human points (train.min_visible)");
  spdlog::info("train: {} training windows ({} left out with under {:g} % of frames with points) and {} "
               "validation windows loaded in {:.1f} s",
               usable, train_cache.size() - usable, 100 * c.min_visible, val_cache.size(), seconds_since(t_load));

  if (!device.is_cpu()) spdlog::info("train: on {}", device.str());
  // Model, loss, optimiser; rank 0's initial weights everywhere.
  torch::manual_seed(c.seed);
  const CaptureNet model(c);
  load_encoder(model, c);
  const bool fixed = fix_encoder(model, c);
  model.module().to(device);
  const auto body_model = bodies::open_body();
  auto body = std::make_shared<const bodies::TorchBody>(*body_model, torch::kFloat32, device);
  const BmlicapLoss loss_fn(body, loss_options(c));
  std::vector<torch::Tensor> params;
  for (auto& p : model.module().parameters())
    if (p.requires_grad()) params.push_back(p);
  torch::optim::AdamW opt(params, torch::optim::AdamWOptions(c.lr).weight_decay(c.weight_decay));
  {
    torch::NoGradGuard g;
    std::vector<torch::Tensor> state = model.module().parameters();
    for (auto& b : model.module().buffers()) state.push_back(b);
    group.broadcast(state);
  }

  TrainSummary summary;
  summary.parameters = parameter_count(model.module());
  summary.train_windows = usable;
  summary.val_windows = val_cache.size();
  summary.last = run.out / "last.pt";
  summary.best = run.out / "best.pt";
  summary.mean_pose_mpjpe_mm = 0;
  int start_epoch = 0;
  int64_t step = 0;
  double best = std::numeric_limits<double>::infinity();
  if (run.resume && fs::exists(summary.last)) {
    const CheckpointMeta meta = load_checkpoint(summary.last, model.module(), &opt, true, device);
    const json m = json::parse(meta.json);
    start_epoch = static_cast<int>(meta.epoch);
    step = meta.step;
    best = m.value("best_val_mpjpe_mm", best);
    for (const auto& r : m.at("history")) summary.history.push_back(record_from(r));
    spdlog::info("train: resumed from {} after epoch {}", summary.last.string(), start_epoch);
  }

  // A fixed encoder sees each window's points once: its features are computed here, not per step.
  torch::Tensor train_features, val_features;
  if (fixed) {
    const auto t_enc = std::chrono::steady_clock::now();
    train_features = encoded_windows(model, train_cache, c.batch, device);
    // Mirrored windows' features follow the originals': window i mirrored is row W + i.
    if (c.augment_mirror)
      train_features = torch::cat({train_features, encoded_windows(model, train_cache, c.batch, device, true)}, 0);
    if (val_cache.size()) val_features = encoded_windows(model, val_cache, c.batch, device);
    spdlog::info("train: fixed encoder; features of {} windows computed in {:.1f} s",
                 train_features.size(0) + (val_features.defined() ? val_features.size(0) : 0), seconds_since(t_enc));
  }

  // Batches per epoch, equal on every rank.
  const size_t per_epoch = train_cache.epoch_batches(0, static_cast<size_t>(c.batch), false, c.min_visible).size();
  const size_t mine = per_epoch / static_cast<size_t>(run.world_size);
  if (mine == 0) throw InputError("train: fewer batches than processes; lower batch or world size");
  const int64_t total_steps = static_cast<int64_t>(mine) * c.epochs;
  const int last_epoch = run.max_epochs > 0 ? std::min(c.epochs, start_epoch + run.max_epochs) : c.epochs;
  model.module().train();
  for (int epoch = start_epoch; epoch < last_epoch; ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    // Dropout and every other LibTorch draw of this epoch.
    torch::manual_seed(c.seed * 1000003ULL + static_cast<uint64_t>(epoch));
    const auto batches =
        train_cache.epoch_batches(static_cast<uint64_t>(epoch), static_cast<size_t>(c.batch), false, c.min_visible);
    std::unique_ptr<Progress> progress;
    if (lead && !run.quiet)
      progress =
          std::make_unique<Progress>(fmt::format("train epoch {}/{}", epoch + 1, c.epochs), mine, "batches");
    EpochRecord rec;
    rec.epoch = epoch + 1;
    for (size_t k = 0; k < mine; ++k) {
      check_memory(run.out.string() + ": training epoch " + std::to_string(epoch + 1));
      const std::vector<size_t>& idx =
          batches[k * static_cast<size_t>(run.world_size) + static_cast<size_t>(run.rank)];
      BatchTensors t = tensors(
          c.augment_yaw ? turned_batch(train_cache, idx, levels, c.seed, epoch) : train_cache.batch(idx), device);
      // Half the windows mirrored, drawn per window and epoch.
      std::vector<size_t> feature_rows = idx;
      if (c.augment_mirror) {
        std::vector<uint8_t> flags(idx.size());
        for (size_t w = 0; w < idx.size(); ++w) {
          flags[w] = capture::augment_mirror(c.seed, static_cast<uint64_t>(epoch), idx[w]) ? 1 : 0;
          if (flags[w]) feature_rows[w] += train_cache.size();
        }
        mirror_flagged(t, flags, reflections_of(train_cache, idx));
      }
      const double lr = learning_rate(c, step, total_steps);
      set_lr(opt, lr);
      const BmlicapOutput out = run_model(model, t, train_features, feature_rows);
      LossTargets target;
      target.levels = t.levels;
      target.rotmats = t.rotmats;
      target.betas = t.betas;
      // L_M on the aggregated levels by default: their finest anchors are the joint prediction.
      // The baselines have no levels: a joint term takes L_M's place.
      const LossTerms terms =
          !model.has_motion_levels()
              ? loss_fn.joints(out.joints, t.joints, out.rotmats, target)
              : loss_fn(c.motion_loss_on == "tmt" ? out.levels : out.refined, out.rotmats, target);
      opt.zero_grad();
      terms.total.backward();
      std::vector<torch::Tensor> grads;
      for (auto& p : params)
        if (p.grad().defined()) grads.push_back(p.grad());
      group.all_reduce_mean(grads);
      if (c.grad_clip > 0) torch::nn::utils::clip_grad_norm_(params, c.grad_clip);
      opt.step();
      // Batch-norm statistics follow rank 0, as DistributedDataParallel's broadcast_buffers.
      if (run.world_size > 1) {
        torch::NoGradGuard g;
        group.broadcast(model.module().buffers());
      }
      ++step;
      const double n = static_cast<double>(k + 1);
      rec.loss += (terms.total.item<double>() - rec.loss) / n;
      rec.loss_motion += (terms.motion.item<double>() - rec.loss_motion) / n;
      rec.loss_theta += (terms.theta.item<double>() - rec.loss_theta) / n;
      rec.loss_fk += (terms.fk.item<double>() - rec.loss_fk) / n;
      rec.lr = lr;
      if (progress) {
        progress->status(fmt::format("loss {:.4f}", rec.loss));
        progress->advance();
      }
    }
    if (progress) progress->finish();
    rec.step = step;
    const Validation v = val_cache.size()
                             ? validate(model, *body, val_cache, c.batch, mean, val_features, device)
                             : validate(model, *body, train_cache, c.batch, mean, train_features, device);
    rec.val_mpjpe_mm = v.mpjpe_mm;
    rec.val_mpjpe_fk_mm = v.mpjpe_fk_mm;
    rec.val_pa_mpjpe_mm = v.pa_mpjpe_mm;
    summary.mean_pose_mpjpe_mm = v.mean_pose_mm;
    rec.seconds = seconds_since(t0);
    summary.history.push_back(rec);
    // The output select_best names decides which epoch best.pt keeps.
    const double score = c.select_best == "joints" ? rec.val_mpjpe_mm : rec.val_mpjpe_fk_mm;
    const bool improved = score < best;
    if (improved) best = score;

    // Checkpoints and logs (rank 0): last every epoch, best when the selected validation MPJPE improves.
    if (lead) {
      json meta{{"config", config_yaml(c)},
                {"best_val_mpjpe_mm", best},
                {"select_best", c.select_best},
                {"history", json::array()}};
      for (const auto& r : summary.history) meta["history"].push_back(record_json(r));
      CheckpointMeta cm{meta.dump(), step, epoch + 1};
      if (improved) save_checkpoint(summary.best, model.module(), nullptr, cm);
      save_checkpoint(summary.last, model.module(), &opt, cm);
      write_metrics(run.out, summary.history);
      spdlog::info(
          "train: epoch {}/{} loss {:.4f} (M {:.4f} theta {:.4f} FK {:.4f}) val MPJPE {:.1f} mm (FK {:.1f}, "
          "PA "
          "{:.1f}; mean pose {:.1f}) {:.1f} s",
          epoch + 1, c.epochs, rec.loss, rec.loss_motion, rec.loss_theta, rec.loss_fk, rec.val_mpjpe_mm,
          rec.val_mpjpe_fk_mm, rec.val_pa_mpjpe_mm, v.mean_pose_mm, rec.seconds);
    }
    // Other ranks keep their parameters beside, to show they agree with rank 0's.
    if (!lead)
      save_checkpoint(run.out / fmt::format("last.rank{}.pt", run.rank), model.module(), nullptr,
                      CheckpointMeta{"{}", step, epoch + 1});
    group.barrier();
  }
  summary.best_val_mpjpe_mm = best;
  return summary;
}

}  // namespace bml::capture_torch
