// `bmlicap pretrain`: PointNet++ pre-training on the single-frame human instances of a dataset
// (per-point body part from the PCD `part` field, joints from motion.npz).
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <Eigen/Geometry>
#include <bml/capture/point_sampling.hpp>
#include <bml/capture/window_dataset.hpp>
#include <bml/core/error.hpp>
#include <bml/core/files.hpp>
#include <bml/core/limits.hpp>
#include <bml/core/npy.hpp>
#include <bml/core/progress.hpp>
#include <bml/core/rng.hpp>
#include <bml/dataset/pcd_io.hpp>
#include <nlohmann/json.hpp>

#include "bml/capture_torch/checkpoint.hpp"
#include "bml/capture_torch/pointnet2.hpp"
#include "bml/capture_torch/trainer.hpp"
#include "training_common.hpp"

namespace bml::capture_torch {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// Every usable frame of a split: N sampled points about their centroid, their parts, the joints.
struct Frames {
  std::vector<float> points, joints;
  std::vector<int64_t> parts;
  size_t count = 0;
};

Frames load_frames(const fs::path& dir, const capture::TrainConfig& c, capture::Split split) {
  const capture::WindowDataset d(dir, capture::window_options(c, c.window), split);
  Frames out;
  capture::SamplingOptions so;
  so.points = c.points;
  so.method =
      c.sampling == "farthest" ? capture::SamplingMethod::kFarthest : capture::SamplingMethod::kRandom;
  for (size_t q = 0; q < d.sequences().size(); ++q) {
    const std::string& name = d.sequences()[q];
    const npy::Archive motion = npy::load_npz(dir / name / "motion.npz");
    const std::vector<double> joints = npy::require(motion, "joints", name).as_double();
    Stream stream(c.seed, capture::sequence_number(name), "capture/pretrain_points");
    for (int f = 0; f < d.sequence_frames()[q]; ++f) {
      const dataset::PointCloud cloud =
          dataset::read_pcd(dir / name / "human" / fmt::format("{:06d}.pcd", f));
      if (cloud.size() < 16) continue;
      capture::Points p(static_cast<Eigen::Index>(cloud.size()), 3);
      for (size_t i = 0; i < cloud.size(); ++i)
        p.row(static_cast<Eigen::Index>(i)) << cloud.x[i], cloud.y[i], cloud.z[i];
      Stream s = stream.sub(static_cast<uint64_t>(f));
      const capture::SampledPoints sp = capture::sample_points(p, so, s);
      const Eigen::RowVector3f centre = sp.points.colwise().mean();
      // The turn of canonical_azimuth, about this frame's own centre.
      const Eigen::Matrix3f turn =
          c.canonical_azimuth ? Eigen::AngleAxisf(static_cast<float>(-capture::view_yaw(centre.data())),
                                                  Eigen::Vector3f::UnitZ())
                                    .toRotationMatrix()
                              : Eigen::Matrix3f::Identity();
      for (int i = 0; i < c.points; ++i) {
        const Eigen::Vector3f v = turn * (sp.points.row(i) - centre).transpose();
        for (int k = 0; k < 3; ++k) out.points.push_back(v[k]);
        const int16_t part = cloud.part.empty() ? -1 : cloud.part[static_cast<size_t>(sp.indices[i])];
        out.parts.push_back(part >= 0 && part < 24 ? part : -1);
      }
      for (int j = 0; j < 24; ++j) {
        const size_t at = static_cast<size_t>(f) * 72 + static_cast<size_t>(j) * 3;
        const Eigen::Vector3f v =
            turn * (Eigen::Vector3f(static_cast<float>(joints[at]), static_cast<float>(joints[at + 1]),
                                    static_cast<float>(joints[at + 2])) -
                    centre.transpose());
        for (int k = 0; k < 3; ++k) out.joints.push_back(v[k]);
      }
      ++out.count;
    }
  }
  return out;
}

struct Split {
  torch::Tensor points, parts, joints;
};

Split as_tensors(const Frames& f, int points, torch::Device device) {
  const auto n = static_cast<int64_t>(f.count);
  return {torch::from_blob(const_cast<float*>(f.points.data()), {n, points, 3}, torch::kFloat).clone().to(device),
          torch::from_blob(const_cast<int64_t*>(f.parts.data()), {n, points}, torch::kLong).clone().to(device),
          torch::from_blob(const_cast<float*>(f.joints.data()), {n, 24, 3}, torch::kFloat).clone().to(device)};
}

}  // namespace

PretrainSummary pretrain(const capture::TrainConfig& c, const PretrainRun& run) {
  at::set_num_threads(std::max(1, run.threads));
  keep_freed_memory();
  const torch::Device device = resolve_device(run.device);
  fs::create_directories(run.out);
  const Frames train_frames = load_frames(run.data, c, capture::Split::kTrain);
  const Frames val_frames = load_frames(run.data, c, capture::Split::kVal);
  if (train_frames.count == 0)
    throw InputError(run.data.string() + ": no human instances in the train split");
  const Split tr = as_tensors(train_frames, c.points, device);
  const Split va = val_frames.count ? as_tensors(val_frames, c.points, device) : tr;

  torch::manual_seed(c.seed);
  PointNet2Encoder encoder(model_config(c).pointnet);
  PointNet2Pretrain net(encoder);
  net->to(device);
  torch::optim::AdamW opt(net->parameters(),
                          torch::optim::AdamWOptions(c.pretrain_lr).weight_decay(c.weight_decay));
  torch::nn::CrossEntropyLoss ce(torch::nn::CrossEntropyLossOptions().ignore_index(-1));
  const int64_t n = tr.points.size(0), batch = c.pretrain_batch;
  PretrainSummary summary;
  summary.train_frames = train_frames.count;
  summary.val_frames = val_frames.count;
  std::string log_lines;
  for (int epoch = 0; epoch < c.pretrain_epochs; ++epoch) {
    torch::manual_seed(c.seed * 1000003ULL + static_cast<uint64_t>(epoch));
    const torch::Tensor order = torch::randperm(n, torch::kLong).to(device);
    net->train();
    std::unique_ptr<Progress> progress;
    const int64_t steps = (n + batch - 1) / batch;
    if (!run.quiet)
      progress = std::make_unique<Progress>(fmt::format("pretrain epoch {}/{}", epoch + 1, c.pretrain_epochs),
                                            static_cast<uint64_t>(steps), "batches");
    double mean_loss = 0, lr = c.pretrain_lr;
    for (int64_t s = 0; s < steps; ++s) {
      check_memory(run.out.string() + ": pre-training epoch " + std::to_string(epoch + 1));
      const torch::Tensor idx = order.slice(0, s * batch, std::min(n, (s + 1) * batch));
      lr = scheduled_lr(c.pretrain_lr, c.pretrain_schedule, 0, epoch * steps + s, c.pretrain_epochs * steps);
      set_lr(opt, lr);
      const PretrainOutput out = net->forward(tr.points.index_select(0, idx));
      const torch::Tensor seg =
          ce(out.part_logits.reshape({-1, 24}), tr.parts.index_select(0, idx).reshape({-1}));
      const torch::Tensor reg = (out.joints - tr.joints.index_select(0, idx)).pow(2).sum(-1).mean();
      const torch::Tensor loss = seg + 100.0 * reg;
      opt.zero_grad();
      loss.backward();
      opt.step();
      mean_loss += (loss.item<double>() - mean_loss) / static_cast<double>(s + 1);
      if (progress) {
        progress->status(fmt::format("loss {:.4f}", mean_loss));
        progress->advance();
      }
    }
    if (progress) progress->finish();

    // Validation: per-point part accuracy and mean joint error.
    torch::NoGradGuard no_grad;
    net->eval();
    double correct = 0, labelled = 0, joint_err = 0;
    for (int64_t s = 0; s < va.points.size(0); s += batch) {
      const int64_t e = std::min(va.points.size(0), s + batch);
      const PretrainOutput out = net->forward(va.points.slice(0, s, e));
      const torch::Tensor parts = va.parts.slice(0, s, e);
      const torch::Tensor known = parts.ge(0);
      correct += (out.part_logits.argmax(-1).eq(parts) & known).sum().item<double>();
      labelled += known.sum().item<double>();
      joint_err += (out.joints - va.joints.slice(0, s, e)).norm(2, -1).mean(1).sum().item<double>();
    }
    summary.val_part_accuracy = labelled > 0 ? correct / labelled : 0;
    summary.val_joint_mm = 1000 * joint_err / static_cast<double>(va.points.size(0));
    log_lines += json{{"epoch", epoch + 1},
                      {"loss", mean_loss},
                      {"lr", lr},
                      {"val_part_accuracy", summary.val_part_accuracy},
                      {"val_joint_mm", summary.val_joint_mm}}
                     .dump() +
                 "\n";
    write_file_atomic(run.out / "pretrain_metrics.jsonl", log_lines);
    spdlog::info("pretrain: epoch {}/{} loss {:.4f} val part accuracy {:.1f}% joints {:.1f} mm", epoch + 1,
                 c.pretrain_epochs, mean_loss, 100 * summary.val_part_accuracy, summary.val_joint_mm);
  }
  summary.encoder = run.out / "encoder.pt";
  save_checkpoint(
      summary.encoder, *encoder, nullptr,
      CheckpointMeta{json{{"kind", "pointnet2_encoder"}, {"points", c.points}}.dump(), 0, c.pretrain_epochs});
  return summary;
}

}  // namespace bml::capture_torch
