#include "bml/capture_torch/trainer.hpp"

#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "bml/capture_torch/bmlicap_model.hpp"
#include "bml/capture_torch/checkpoint.hpp"
#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "bml/core/npy.hpp"
#include "bml/sim/generator.hpp"
#include "bml/testsupport/generated_dataset.hpp"
#include "bml/testsupport/process.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace bml::capture_torch {
namespace {
namespace fs = std::filesystem;

// A small generated dataset: 5 sequences of 24 frames (some in val), an OS1-32 at 4-6 m.
const fs::path& dataset_dir() {
  static const fs::path dir = [] {
    sim::GeneratorConfig c = test::small_scenario(77, 5, 24, "os1-32");
    c.dataset.val_fraction = 0.3;
    c.sensor.columns = 512;
    c.scene.clutter.count = 2;
    return test::generated_dataset(c, "trainer_dataset");
  }();
  return dir;
}

capture::TrainConfig small_config() {
  capture::TrainConfig c;
  c.model = "tiny";
  c.window = 16;
  c.stride = 8;
  c.points = 64;
  c.batch = 2;
  c.epochs = 2;
  c.warmup_steps = 2;
  c.lr = 1e-3;
  return c;
}

TrainRun run_in(const fs::path& out) {
  TrainRun r;
  r.data = dataset_dir();
  r.out = out;
  r.threads = 1;
  r.quiet = true;
  return r;
}

// Every parameter and buffer of two checkpoints, compared exactly.
void expect_same_weights(const fs::path& a, const fs::path& b) {
  BmlicapModel ma(BmlicapConfig::tiny()), mb(BmlicapConfig::tiny());
  load_checkpoint(a, *ma);
  load_checkpoint(b, *mb);
  const auto pa = ma->named_parameters(), pb = mb->named_parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (const auto& item : pa) ASSERT_TRUE(torch::equal(item.value(), pb[item.key()])) << item.key();
  const auto ba = ma->named_buffers(), bb = mb->named_buffers();
  for (const auto& item : ba) ASSERT_TRUE(torch::equal(item.value(), bb[item.key()])) << item.key();
}

// best.pt holds the epoch with the lowest `metric` of the history, and the summary its value.
void expect_best_is_lowest(const fs::path& out, const TrainSummary& s, double EpochRecord::*metric) {
  const auto lowest =
      std::min_element(s.history.begin(), s.history.end(),
                       [&](const EpochRecord& a, const EpochRecord& b) { return a.*metric < b.*metric; });
  EXPECT_EQ(s.best_val_mpjpe_mm, (*lowest).*metric);
  BmlicapModel m(BmlicapConfig::tiny());
  EXPECT_EQ(load_checkpoint(out / "best.pt", *m).epoch, lowest->epoch);
}

// Training stopped after one epoch, as after a kill between epochs, then resumed to the end.
TrainSummary train_in_two_calls(const capture::TrainConfig& c, const fs::path& out) {
  TrainRun first = run_in(out);
  first.max_epochs = 1;
  EXPECT_EQ(train(c, first).history.size(), 1u);
  TrainRun rest = run_in(out);
  rest.resume = true;
  return train(c, rest);
}

TEST(Trainer, WritesCheckpointsAndMetricsAndLearns) {
  const fs::path out = test::scratch_dir() / "run";
  capture::TrainConfig c = small_config();
  c.epochs = 3;
  const TrainSummary s = train(c, run_in(out));
  ASSERT_EQ(s.history.size(), 3u);
  EXPECT_TRUE(fs::exists(out / "best.pt"));
  EXPECT_TRUE(fs::exists(out / "last.pt"));
  const std::string jsonl = read_file(out / "metrics.jsonl");
  EXPECT_EQ(std::count(jsonl.begin(), jsonl.end(), '\n'), 3);
  EXPECT_NE(read_file(out / "metrics.csv").find("val_mpjpe_mm"), std::string::npos);
  // The training loss falls and the validation error is finite and recorded as the best.
  EXPECT_LT(s.history.back().loss, s.history.front().loss);
  EXPECT_TRUE(std::isfinite(s.best_val_mpjpe_mm));
  EXPECT_GT(s.mean_pose_mpjpe_mm, 10.0);
  EXPECT_GT(s.train_windows, 4u);
  expect_best_is_lowest(out, s, &EpochRecord::val_mpjpe_fk_mm);
}

TEST(Trainer, SelectBestJointsKeepsTheEpochOfTheLowestRegressedJointError) {
  const fs::path out = test::scratch_dir() / "run";
  capture::TrainConfig c = small_config();
  c.epochs = 3;
  c.select_best = "joints";
  const TrainSummary s = train(c, run_in(out));
  ASSERT_EQ(s.history.size(), 3u);
  expect_best_is_lowest(out, s, &EpochRecord::val_mpjpe_mm);
}

TEST(Trainer, ResumeEndsWithTheParametersOfAnUninterruptedRun) {
  const fs::path scratch = test::scratch_dir();
  const fs::path whole = scratch / "whole", split = scratch / "split";
  const capture::TrainConfig c = small_config();
  train(c, run_in(whole));
  const TrainSummary s = train_in_two_calls(c, split);
  ASSERT_EQ(s.history.size(), 2u);
  expect_same_weights(whole / "last.pt", split / "last.pt");
}

// Turned windows: the training sees other inputs than without the turn, the same ones in every
// run, and a resumed run ends where an uninterrupted one does.
TEST(Trainer, YawAugmentationIsSeededAndResumable) {
  const fs::path scratch = test::scratch_dir();
  capture::TrainConfig c = small_config();
  c.augment_yaw = true;
  const TrainSummary a = train(c, run_in(scratch / "a"));
  const TrainSummary b = train(c, run_in(scratch / "b"));
  ASSERT_EQ(a.history.size(), 2u);
  EXPECT_EQ(a.history[0].loss, b.history[0].loss);
  EXPECT_EQ(a.history[1].loss, b.history[1].loss);
  expect_same_weights(scratch / "a" / "last.pt", scratch / "b" / "last.pt");
  const TrainSummary plain = train(small_config(), run_in(scratch / "plain"));
  EXPECT_NE(a.history[0].loss, plain.history[0].loss);
  train_in_two_calls(c, scratch / "split");
  expect_same_weights(scratch / "a" / "last.pt", scratch / "split" / "last.pt");
  // A fixed encoder computes its features once: no turned windows with it.
  capture::TrainConfig both = c;
  both.freeze_encoder = true;
  both.encoder.resolved = scratch / "a" / "best.pt";
  both.encoder.text = both.encoder.resolved.string();
  EXPECT_THROW(train(both, run_in(scratch / "both")), InputError);
}

TEST(Trainer, MirrorAugmentationIsSeededAndResumable) {
  const fs::path scratch = test::scratch_dir();
  capture::TrainConfig c = small_config();
  c.canonical_azimuth = true;
  c.augment_mirror = true;
  const TrainSummary a = train(c, run_in(scratch / "a"));
  const TrainSummary b = train(c, run_in(scratch / "b"));
  ASSERT_EQ(a.history.size(), 2u);
  EXPECT_EQ(a.history[1].loss, b.history[1].loss);
  expect_same_weights(scratch / "a" / "last.pt", scratch / "b" / "last.pt");
  capture::TrainConfig unmirrored = c;
  unmirrored.augment_mirror = false;
  EXPECT_NE(a.history[0].loss, train(unmirrored, run_in(scratch / "plain")).history[0].loss);
  train_in_two_calls(c, scratch / "split");
  expect_same_weights(scratch / "a" / "last.pt", scratch / "split" / "last.pt");
  // A fixed encoder: the mirrored windows' features are computed once, beside the originals'.
  auto encoder = BmlicapModel(BmlicapConfig::tiny())->encoder();
  save_checkpoint(scratch / "encoder.pt", *encoder, nullptr, CheckpointMeta{});
  capture::TrainConfig fixed = c;
  fixed.freeze_encoder = true;
  fixed.encoder.resolved = scratch / "encoder.pt";
  fixed.encoder.text = fixed.encoder.resolved.string();
  const TrainSummary fa = train(fixed, run_in(scratch / "fa")), fb = train(fixed, run_in(scratch / "fb"));
  EXPECT_TRUE(std::isfinite(fa.history[1].loss));
  EXPECT_EQ(fa.history[1].loss, fb.history[1].loss);
  // The mirror plane is y = 0 only in the canonical frame.
  capture::TrainConfig turning = c;
  turning.canonical_azimuth = false;
  EXPECT_THROW(train(turning, run_in(scratch / "turning")), InputError);
}

// `bmlicap train` as a child process: SIGKILL once the first epoch's checkpoint is written,
// then --resume; it ends with the parameters of an uninterrupted run.
TEST(Trainer, KilledTrainingResumesToTheSameParameters) {
  const fs::path exe = test::binary_dir() / "bin" / "bmlicap";
  if (!fs::exists(exe)) GTEST_SKIP() << "bmlicap not built: " << exe;
  const fs::path scratch = test::scratch_dir();
  const auto start = [&](const fs::path& out, bool resume) {
    std::vector<std::string> args{exe.string(), "--threads",  "1",        "--log-level",
                                  "warn",       "train",      "--data",   dataset_dir().string(),
                                  "--out",      out.string(), "--epochs", "3",
                                  "--set",      "points=64",  "--set",    "batch=2",
                                  "--set",      "stride=8"};
    if (resume) args.push_back("--resume");
    return test::spawn(args);
  };
  ASSERT_EQ(test::wait_exit(start(scratch / "whole", false)), 0);
  const pid_t child = start(scratch / "killed", false);
  for (int i = 0; i < 60000 && !fs::exists(scratch / "killed" / "last.pt"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(child, SIGKILL);
  EXPECT_EQ(test::wait_exit(child), -1);
  ASSERT_EQ(test::wait_exit(start(scratch / "killed", true)), 0);
  expect_same_weights(scratch / "whole" / "last.pt", scratch / "killed" / "last.pt");
  expect_same_weights(scratch / "whole" / "best.pt", scratch / "killed" / "best.pt");
}

TEST(Trainer, InferWritesSmplConventionPredictions) {
  const fs::path scratch = test::scratch_dir();
  const fs::path out = scratch / "run";
  train(small_config(), run_in(out));
  InferRun r;
  r.data = dataset_dir();
  r.checkpoint = out / "best.pt";
  r.out = scratch / "pred";
  r.split = "all";
  const InferSummary s = infer(r);
  EXPECT_EQ(s.sequences, 5);
  EXPECT_EQ(s.frames, 5 * 24);
  const npy::Archive a = npy::load_npz(r.out / "seq_000000.npz");
  EXPECT_EQ(a.at("poses").shape, (std::vector<size_t>{24, 72}));
  EXPECT_EQ(a.at("joints").shape, (std::vector<size_t>{24, 24, 3}));
  EXPECT_EQ(a.at("joints_fk").shape, (std::vector<size_t>{24, 24, 3}));
  EXPECT_EQ(a.at("trans").shape, (std::vector<size_t>{24, 3}));
  // Predicted joints sit near the subject (4-6 m away), in the sensor frame.
  const auto j = a.at("joints").as_double();
  const double d = std::hypot(j[0], j[1]);
  EXPECT_GT(d, 2.0);
  EXPECT_LT(d, 8.0);

  // Every window two frames apart, blended: the joints move towards the other windows' and the
  // rotations stay rotations (FK keeps the bones' lengths, which a mean of joints would shorten).
  r.stride = 2;
  r.blend = "mean";
  r.out = scratch / "pred_mean";
  EXPECT_EQ(infer(r).frames, 5 * 24);
  const npy::Archive m = npy::load_npz(r.out / "seq_000000.npz");
  const auto jm = m.at("joints").as_double(), fk = a.at("joints_fk").as_double(),
             fkm = m.at("joints_fk").as_double();
  double moved = 0;
  for (size_t i = 0; i < j.size(); ++i) moved = std::max(moved, std::abs(jm[i] - j[i]));
  EXPECT_GT(moved, 1e-4);
  EXPECT_LT(moved, 0.5);
  const auto bone = [](const std::vector<double>& p, size_t f, size_t from, size_t to) {
    const size_t x = f * 72 + from * 3, y = f * 72 + to * 3;
    return std::hypot(p[x] - p[y], p[x + 1] - p[y + 1], p[x + 2] - p[y + 2]);
  };
  for (size_t f = 0; f < 24; ++f)
    for (const auto& [pa, ch] : {std::pair<size_t, size_t>{1, 4}, {4, 7}, {16, 18}, {18, 20}})
      EXPECT_NEAR(bone(fkm, f, pa, ch), bone(fk, f, pa, ch), 1e-4) << "frame " << f << " joint " << ch;

  // The flip test (each window also mirrored about the plane through the sensor and the subject):
  // other joints, the same sensor-frame neighbourhood, and rotations that keep the bones.
  r.stride = 0;
  r.blend = "central";
  r.flip = 1;
  r.out = scratch / "pred_flip";
  EXPECT_EQ(infer(r).frames, 5 * 24);
  const npy::Archive fl = npy::load_npz(r.out / "seq_000000.npz");
  const auto jf = fl.at("joints").as_double(), fkf = fl.at("joints_fk").as_double();
  double flipped = 0;
  for (size_t i = 0; i < j.size(); ++i) flipped = std::max(flipped, std::abs(jf[i] - j[i]));
  EXPECT_GT(flipped, 1e-4);
  EXPECT_LT(flipped, 0.5);
  for (size_t f = 0; f < 24; ++f)
    for (const auto& [pa, ch] : {std::pair<size_t, size_t>{1, 4}, {4, 7}, {16, 18}, {18, 20}})
      EXPECT_NEAR(bone(fkf, f, pa, ch), bone(fk, f, pa, ch), 1e-4) << "frame " << f << " joint " << ch;
}

// canonical_azimuth (pre-training, training and inference) with span features: the predictions
// come back in the sensor frame, at the subject.
TEST(Trainer, CanonicalAzimuthPredictsInTheSensorFrame) {
  const fs::path scratch = test::scratch_dir();
  capture::TrainConfig c = small_config();
  c.canonical_azimuth = true;
  c.span_features = true;
  c.pretrain_epochs = 1;
  c.pretrain_batch = 8;
  PretrainRun p;
  p.data = dataset_dir();
  p.out = scratch / "pretrain";
  p.quiet = true;
  const PretrainSummary ps = pretrain(c, p);
  EXPECT_TRUE(std::isfinite(ps.val_joint_mm));
  c.encoder.text = ps.encoder.string();
  c.encoder.resolved = ps.encoder;
  c.epochs = 1;
  const fs::path out = scratch / "run";
  train(c, run_in(out));
  InferRun r;
  r.data = dataset_dir();
  r.checkpoint = out / "best.pt";
  r.out = scratch / "pred";
  r.split = "all";
  EXPECT_EQ(infer(r).frames, 5 * 24);
  // The pelvis within a metre of the truth in the sensor frame. Joints left in the turned frame
  // would lie on the sensor's +X axis, which some subjects walk more than 1.5 m away from.
  double worst = 0, off_axis = 0;
  for (int s = 0; s < 5; ++s) {
    const std::string name = "seq_00000" + std::to_string(s);
    const auto pred = npy::load_npz(r.out / (name + ".npz")).at("joints").as_double();
    const auto gt = npy::load_npz(dataset_dir() / name / "motion.npz").at("joints").as_double();
    for (size_t f = 0; f < 24; ++f) {
      worst = std::max(worst, std::hypot(pred[f * 72] - gt[f * 72], pred[f * 72 + 1] - gt[f * 72 + 1]));
      off_axis = std::max(off_axis, std::abs(gt[f * 72 + 1]));
    }
  }
  EXPECT_LT(worst, 1.0);
  EXPECT_GT(off_axis, 1.5);
  // Yaw augmentation turns the windows away from the canonical azimuth: not both.
  c.augment_yaw = true;
  c.freeze_encoder = false;
  EXPECT_THROW(train(c, run_in(scratch / "both")), InputError);
}

TEST(Trainer, BaselinesTrainOnTheSameDataPathAndInfer) {
  const fs::path scratch = test::scratch_dir();
  for (const char* arch : {"lidarcap", "livehps"}) {
    capture::TrainConfig c = small_config();
    c.architecture = arch;
    const TrainSummary s = train(c, run_in(scratch / arch));
    ASSERT_EQ(s.history.size(), 2u) << arch;
    // The joint term takes L_M's place and falls; the checkpoint names its architecture.
    EXPECT_GT(s.history.front().loss_motion, 0.0) << arch;
    EXPECT_LT(s.history.back().loss, s.history.front().loss) << arch;
    EXPECT_TRUE(std::isfinite(s.best_val_mpjpe_mm)) << arch;
    InferRun r;
    r.data = dataset_dir();
    r.checkpoint = scratch / arch / "best.pt";
    r.out = scratch / (std::string(arch) + "_pred");
    r.split = "all";
    EXPECT_EQ(infer(r).frames, 5 * 24) << arch;
    const npy::Archive a = npy::load_npz(r.out / "seq_000000.npz");
    EXPECT_EQ(a.at("joints").shape[1], 24u) << arch;
  }
  // LiveHPS has no PointNet++ to take pre-trained weights.
  capture::TrainConfig c = small_config();
  c.architecture = "livehps";
  c.encoder.resolved = scratch / "lidarcap" / "best.pt";
  c.encoder.text = c.encoder.resolved.string();
  EXPECT_THROW(train(c, run_in(scratch / "livehps_encoder")), InputError);
}

// Every ablation trains on the same data path, and its checkpoint rebuilds the ablated model.
TEST(Trainer, AblationsTrainAndInfer) {
  const fs::path scratch = test::scratch_dir();
  for (const std::string& name : capture::ablation_names()) {
    capture::TrainConfig c = capture::with_ablation(small_config(), name);
    c.epochs = 1;
    const TrainSummary s = train(c, run_in(scratch / name));
    EXPECT_TRUE(std::isfinite(s.best_val_mpjpe_mm)) << name;
    InferRun r;
    r.data = dataset_dir();
    r.checkpoint = scratch / name / "best.pt";
    r.out = scratch / (name + "_pred");
    r.split = "all";
    EXPECT_EQ(infer(r).frames, 5 * 24) << name;
  }
  EXPECT_THROW(capture::with_ablation(small_config(), "no_pointnet"), InputError);
  capture::TrainConfig bad = small_config();
  bad.level_strides = {4, 1, 2};
  EXPECT_THROW(train(bad, run_in(scratch / "bad")), InputError);
  EXPECT_FALSE(fs::exists(scratch / "bad"));
}

TEST(Trainer, PretrainedEncoderLoadsIntoTraining) {
  const fs::path scratch = test::scratch_dir();
  capture::TrainConfig c = small_config();
  c.pretrain_epochs = 2;
  c.pretrain_batch = 8;
  c.pretrain_schedule = "cosine";
  PretrainRun p;
  p.data = dataset_dir();
  p.out = scratch / "pretrain";
  p.quiet = true;
  const PretrainSummary s = pretrain(c, p);
  EXPECT_GT(s.train_frames, 50u);
  EXPECT_GT(s.val_part_accuracy, 1.0 / 24);  // better than chance over 24 parts
  EXPECT_LE(s.val_part_accuracy, 1.0);
  EXPECT_TRUE(std::isfinite(s.val_joint_mm));
  EXPECT_NE(read_file(p.out / "pretrain_metrics.jsonl").find("val_part_accuracy"), std::string::npos);
  // The learning rate decays by the cosine over both epochs (its last step's rate logged per epoch);
  // a constant schedule keeps it.
  const auto logged_lr = [](const fs::path& metrics) {
    std::vector<double> lr;
    std::istringstream lines(read_file(metrics));
    for (std::string line; std::getline(lines, line);) lr.push_back(nlohmann::json::parse(line).at("lr"));
    return lr;
  };
  const std::vector<double> cosine = logged_lr(p.out / "pretrain_metrics.jsonl");
  ASSERT_EQ(cosine.size(), 2u);
  EXPECT_NEAR(cosine[0], 0.5 * c.pretrain_lr, 0.1 * c.pretrain_lr);
  EXPECT_LT(cosine[1], 0.05 * c.pretrain_lr);
  capture::TrainConfig flat = c;
  flat.pretrain_epochs = 1;
  flat.pretrain_schedule = "constant";
  PretrainRun pf = p;
  pf.out = scratch / "pretrain_constant";
  pretrain(flat, pf);
  EXPECT_EQ(logged_lr(pf.out / "pretrain_metrics.jsonl"), std::vector<double>{c.pretrain_lr});
  // The training config's encoder: the trained model starts from those weights.
  c.encoder.text = s.encoder.string();
  c.encoder.resolved = s.encoder;
  c.freeze_encoder = true;
  c.epochs = 1;
  train(c, run_in(scratch / "train"));
  BmlicapModel m(BmlicapConfig::tiny());
  load_checkpoint(scratch / "train" / "last.pt", *m);
  auto pre = BmlicapModel(BmlicapConfig::tiny())->encoder();
  load_checkpoint(s.encoder, *pre);
  const auto trained = m->encoder()->named_parameters();
  for (const auto& item : pre->named_parameters())
    ASSERT_TRUE(torch::equal(item.value(), trained[item.key()])) << item.key();
  // Fixed means its batch-norm statistics too.
  const auto trained_buffers = m->encoder()->named_buffers();
  for (const auto& item : pre->named_buffers())
    ASSERT_TRUE(torch::equal(item.value(), trained_buffers[item.key()])) << item.key();
  // A fixed encoder without pre-trained weights is a config error.
  capture::TrainConfig unfixed = small_config();
  unfixed.freeze_encoder = true;
  EXPECT_THROW(train(unfixed, run_in(scratch / "unfixed")), InputError);
}

TEST(Trainer, BadDatasetIsAnInputError) {
  const fs::path scratch = test::scratch_dir();
  TrainRun r = run_in(scratch / "out");
  r.data = scratch / "missing";
  EXPECT_THROW(train(small_config(), r), InputError);
}

// An explicit cpu trains as the default does, and a CUDA device the machine lacks is an input
// error before anything is written. With CUDA: a CPU checkpoint infers on the GPU as on the CPU,
// and a run trained on the GPU resumes and infers on the CPU.
TEST(Trainer, RunsOnTheDeviceItNames) {
  const fs::path scratch = test::scratch_dir();
  capture::TrainConfig c = small_config();
  c.epochs = 1;
  const TrainSummary host = train(c, run_in(scratch / "default"));
  TrainRun cpu = run_in(scratch / "cpu");
  cpu.device = "cpu";
  train(c, cpu);
  expect_same_weights(scratch / "default" / "last.pt", scratch / "cpu" / "last.pt");
  InferRun r;
  r.data = dataset_dir();
  r.checkpoint = scratch / "cpu" / "best.pt";
  r.out = scratch / "pred_cpu";
  r.split = "all";
  r.device = "cpu";
  EXPECT_EQ(infer(r).frames, 5 * 24);
  const auto on_cpu = npy::load_npz(r.out / "seq_000000.npz").at("joints").as_double();

  TrainRun gpu = run_in(scratch / "cuda");
  gpu.device = "cuda";
  r.device = "cuda";
  r.out = scratch / "pred_cuda";
  if (!torch::cuda::is_available()) {
    EXPECT_THROW(train(c, gpu), InputError);
    EXPECT_FALSE(fs::exists(gpu.out));
    EXPECT_THROW(infer(r), InputError);
    EXPECT_FALSE(fs::exists(r.out));
    return;
  }
  EXPECT_EQ(infer(r).frames, 5 * 24);
  const auto on_gpu = npy::load_npz(r.out / "seq_000000.npz").at("joints").as_double();
  ASSERT_EQ(on_gpu.size(), on_cpu.size());
  for (size_t i = 0; i < on_cpu.size(); ++i) ASSERT_NEAR(on_gpu[i], on_cpu[i], 1e-3) << i;
  const TrainSummary trained = train(c, gpu);
  EXPECT_NEAR(trained.history[0].loss, host.history[0].loss, 0.05 * host.history[0].loss);
  c.epochs = 2;
  TrainRun resumed = run_in(scratch / "cuda");
  resumed.resume = true;
  resumed.device = "cpu";
  EXPECT_EQ(train(c, resumed).history.size(), 2u);
  r.checkpoint = gpu.out / "last.pt";
  r.device = "cpu";
  r.out = scratch / "pred_resumed";
  EXPECT_EQ(infer(r).frames, 5 * 24);
}

int free_port() {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &n);
  ::close(s);
  return ntohs(a.sin_port);
}

// Two `bmlicap train` processes on loopback: gradients are all-reduced, so both ranks end with
// identical parameters, and those differ from a single-process run on rank 0's batches only.
TEST(Trainer, TwoProcessesOnLoopbackHoldIdenticalParameters) {
  const fs::path exe = test::binary_dir() / "bin" / "bmlicap";
  if (!fs::exists(exe)) GTEST_SKIP() << "bmlicap not built: " << exe;
  const fs::path scratch = test::scratch_dir();
  const fs::path out = scratch / "ddp";
  const std::string master = "127.0.0.1:" + std::to_string(free_port());
  auto command = [&](int rank) {
    return exe.string() + " --threads 1 train --data " + dataset_dir().string() + " --out " + out.string() +
           " --epochs 1 --set points=64 --set batch=2 --set stride=8 --world-size 2 --rank " +
           std::to_string(rank) + " --master " + master + " > " +
           (out.string() + "." + std::to_string(rank)) + ".log 2>&1";
  };
  fs::create_directories(out);
  FILE* r1 = popen(command(1).c_str(), "r");
  const int s0 = std::system(command(0).c_str());
  const int s1 = pclose(r1);
  ASSERT_EQ(WEXITSTATUS(s0), 0) << read_file(out.string() + ".0.log");
  ASSERT_EQ(WEXITSTATUS(s1), 0) << read_file(out.string() + ".1.log");
  expect_same_weights(out / "last.pt", out / "last.rank1.pt");
  // A lone process on the same data ends elsewhere: the other rank's gradients mattered.
  capture::TrainConfig c = small_config();
  c.epochs = 1;
  const fs::path alone = scratch / "alone";
  train(c, run_in(alone));
  BmlicapModel a(BmlicapConfig::tiny()), b(BmlicapConfig::tiny());
  load_checkpoint(out / "last.pt", *a);
  load_checkpoint(alone / "last.pt", *b);
  bool differ = false;
  for (const auto& item : a->named_parameters())
    differ = differ || !torch::equal(item.value(), b->named_parameters()[item.key()]);
  EXPECT_TRUE(differ);
}

}  // namespace
}  // namespace bml::capture_torch
