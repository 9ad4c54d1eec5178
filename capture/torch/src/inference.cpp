// `bmlicap infer`: sliding-window inference of a trained model over a dataset split.
#include <torch/torch.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <bml/bodies/body_model.hpp>
#include <bml/bodies/frames.hpp>
#include <bml/bodies_torch/torch_body.hpp>
#include <bml/core/config.hpp>
#include <bml/core/error.hpp>
#include <bml/core/limits.hpp>
#include <bml/core/npy.hpp>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "bml/capture_torch/checkpoint.hpp"
#include "bml/capture_torch/stgcn.hpp"
#include "bml/capture_torch/trainer.hpp"
#include "bml/capture_torch/mirror.hpp"
#include "capture_net.hpp"
#include "training_common.hpp"

namespace bml::capture_torch {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// The rotation closest to m in the Frobenius norm (m a weighted sum of rotations: their chordal mean).
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& m) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

}  // namespace

InferSummary infer(const InferRun& run) {
  at::set_num_threads(std::max(1, run.threads));
  keep_freed_memory();
  const torch::Device device = resolve_device(run.device);
  torch::NoGradGuard no_grad;
  const CheckpointMeta meta = read_checkpoint_meta(run.checkpoint);
  capture::TrainConfig c;
  try {
    cfg::read(cfg::parse(json::parse(meta.json).at("config").get<std::string>(), run.checkpoint.string()), c);
  } catch (const json::exception& e) {
    throw InputError(run.checkpoint.string() + ": not a bmlicap training checkpoint (" + e.what() + ")");
  }
  if (run.refine_steps > 0) c.refine_steps = run.refine_steps;
  if (run.stride > 0) c.infer_stride = run.stride;
  if (!run.blend.empty()) c.infer_blend = run.blend;
  if (run.flip >= 0) c.infer_flip = run.flip == 1;
  if (c.infer_blend != "central" && c.infer_blend != "mean")
    throw InputError("infer: blend must be central or mean, not '" + c.infer_blend + "'");
  const CaptureNet model(c);
  load_checkpoint(run.checkpoint, model.module(), nullptr, true);
  model.module().to(device);
  model.module().eval();
  const auto body_model = bodies::open_body();
  const bodies::TorchBody body(*body_model);
  // The rest pelvis of the zero shape: SMPL trans = pelvis - rest pelvis.
  const torch::Tensor rest = body.rest_joints(torch::zeros({1, body.num_betas()})).to(torch::kDouble);
  const double rest_pelvis[3] = {rest[0][0][0].item<double>(), rest[0][0][1].item<double>(),
                                 rest[0][0][2].item<double>()};

  const capture::WindowDataset data(run.data, capture::window_options(c, c.infer_stride),
                                    split_of(run.split));
  fs::create_directories(run.out);
  InferSummary s;
  const auto t0 = std::chrono::steady_clock::now();
  for (size_t q = 0; q < data.sequences().size(); ++q) {
    const std::string& name = data.sequences()[q];
    const int frames = data.sequence_frames()[q];
    const std::vector<capture::Window> windows = data.load_sequence(static_cast<int>(q));
    if (windows.empty()) continue;
    // Per frame: the prediction of the window where it is most central (central), or the mean of
    // every window's weighted by centrality, rotations projected back onto SO(3) (mean).
    const bool blend = c.infer_blend == "mean";
    std::vector<double> weight(static_cast<size_t>(frames), 0.0);
    std::vector<double> centrality(static_cast<size_t>(frames), -std::numeric_limits<double>::infinity());
    std::vector<Eigen::Matrix3d> rot_sum(static_cast<size_t>(frames) * 24, Eigen::Matrix3d::Zero());
    std::vector<double> joint_sum(static_cast<size_t>(frames) * 72, 0.0);
    const int batch = std::max(1, c.batch);
    for (size_t w0 = 0; w0 < windows.size(); w0 += static_cast<size_t>(batch)) {
      check_memory(run.out.string() + ": inference");
      std::vector<size_t> idx;
      for (size_t i = w0; i < std::min(windows.size(), w0 + static_cast<size_t>(batch)); ++i)
        idx.push_back(i);
      const capture::Batch b = capture::assemble_batch(windows, idx);
      const torch::Tensor points = to_tensor(b.points, device);
      const BmlicapOutput out = model.forward(points);
      // The blending runs on the host.
      torch::Tensor rots = out.rotmats.to(torch::kCPU, torch::kDouble);
      torch::Tensor joints_out = out.joints.to(torch::kCPU, torch::kFloat);
      // The flip test: the mirrored window's prediction, mirrored back, joins the window's own.
      // Rotations are summed here and projected onto SO(3) after blending.
      if (c.infer_flip) {
        std::vector<const capture::Window*> picked;
        for (size_t i : idx) picked.push_back(&windows[i]);
        const torch::Tensor reflections = frame_reflections(picked);
        const BmlicapOutput m = model.forward(mirror_points(points, reflections.to(device)));
        joints_out = 0.5 * (joints_out + mirror_joints(m.joints.to(torch::kCPU, torch::kFloat), reflections));
        rots = rots + mirror_rotmats(m.rotmats.to(torch::kCPU, torch::kDouble), reflections);
      }
      rots = rots.contiguous();
      joints_out = joints_out.contiguous();
      const auto r_acc = rots.accessor<double, 5>();
      for (size_t k = 0; k < idx.size(); ++k) {
        const capture::Window& w = windows[idx[k]];
        for (int t = 0; t < w.frames; ++t) {
          if (w.padded[static_cast<size_t>(t)]) continue;
          const auto f = static_cast<size_t>(w.frame_index[static_cast<size_t>(t)]);
          const double score = 0.5 * w.frames - std::abs(t - 0.5 * (w.frames - 1));
          if (!blend && score <= centrality[f]) continue;
          const double wt = blend ? score : 1.0;
          if (!blend) {
            centrality[f] = score;
            weight[f] = 0;
            std::fill_n(joint_sum.begin() + static_cast<std::ptrdiff_t>(f * 72), 72, 0.0);
            std::fill_n(rot_sum.begin() + static_cast<std::ptrdiff_t>(f * 24), 24, Eigen::Matrix3d::Zero());
          }
          const auto kk = static_cast<int64_t>(k);
          Eigen::Matrix3d root;
          for (int a = 0; a < 3; ++a)
            for (int e = 0; e < 3; ++e) root(a, e) = r_acc[kk][t][0][a][e];
          // Back in the sensor frame and the sensor-aligned body frame.
          const torch::Tensor centred = joints_out[kk][t].contiguous();
          std::array<float, 72> sensor{};
          capture::uncentre_frame(w, t, centred.data_ptr<float>(), sensor.data(), root);
          weight[f] += wt;
          for (size_t i = 0; i < 72; ++i) joint_sum[f * 72 + i] += wt * sensor[i];
          rot_sum[f * 24] += wt * root;
          for (int j = 1; j < 24; ++j) {
            Eigen::Matrix3d r;
            for (int a = 0; a < 3; ++a)
              for (int e = 0; e < 3; ++e) r(a, e) = r_acc[kk][t][j][a][e];
            rot_sum[f * 24 + static_cast<size_t>(j)] += wt * r;
          }
        }
      }
    }
    torch::Tensor joints = torch::zeros({frames, 24, 3}, torch::kDouble);
    torch::Tensor rot = torch::zeros({frames, 24, 3, 3}, torch::kDouble);
    {
      auto j_out = joints.accessor<double, 3>();
      auto r_out = rot.accessor<double, 4>();
      for (size_t f = 0; f < static_cast<size_t>(frames); ++f) {
        if (weight[f] <= 0) continue;
        for (size_t i = 0; i < 72; ++i) j_out[f][i / 3][i % 3] = joint_sum[f * 72 + i] / weight[f];
        for (size_t j = 0; j < 24; ++j) {
          const Eigen::Matrix3d r = nearest_rotation(rot_sum[f * 24 + j]);
          for (int a = 0; a < 3; ++a)
            for (int e = 0; e < 3; ++e) r_out[f][j][a][e] = r(a, e);
        }
      }
    }
    rot = rot.to(torch::kFloat);

    // SMPL convention: root back in the dataset's body frame, trans from the predicted pelvis.
    const npy::Archive motion = npy::load_npz(run.data / name / "motion.npz");
    const Eigen::Matrix4d ws = capture::motion_transform(motion, "world_from_sensor", name);
    const Eigen::Matrix4d wb = capture::motion_transform(motion, "world_from_body", name);
    const Eigen::Matrix4d body_from_sensor = wb.inverse() * ws;
    const Eigen::Matrix3d sensor_from_body = body_from_sensor.topLeftCorner<3, 3>().transpose();
    const torch::Tensor fk = body.joints(rot, torch::zeros({frames, body.num_betas()})).to(torch::kDouble);
    const torch::Tensor aa = matrix_to_axis_angle(rot).to(torch::kDouble).contiguous();
    const torch::Tensor rd = rot.to(torch::kDouble).contiguous(), jd = joints.to(torch::kDouble).contiguous();
    const auto aa_a = aa.accessor<double, 3>();
    const auto r_a = rd.accessor<double, 4>();
    const auto j_a = jd.accessor<double, 3>();
    const torch::Tensor fkc = fk.contiguous();
    const auto fk_a = fkc.accessor<double, 3>();
    std::vector<double> poses, trans, pj, pfk;
    for (int f = 0; f < frames; ++f) {
      Eigen::Matrix3d r;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) r(a, b) = r_a[f][0][a][b];
      const Eigen::AngleAxisd root(bodies::root_from_sensor_aligned(sensor_from_body, r));
      for (int d = 0; d < 3; ++d) poses.push_back(root.angle() * root.axis()[d]);
      for (int k = 1; k < 24; ++k)
        for (int d = 0; d < 3; ++d) poses.push_back(aa_a[f][k][d]);
      const Eigen::Vector3d pelvis(j_a[f][0][0], j_a[f][0][1], j_a[f][0][2]);
      const Eigen::Vector3d pelvis_body = (body_from_sensor * pelvis.homogeneous()).head<3>();
      for (int d = 0; d < 3; ++d) trans.push_back(pelvis_body[d] - rest_pelvis[d]);
      for (int k = 0; k < 24; ++k) {
        // FK about the pelvis in the sensor-aligned body frame, turned into the sensor frame.
        const Eigen::Vector3d about(fk_a[f][k][0] - fk_a[f][0][0], fk_a[f][k][1] - fk_a[f][0][1],
                                    fk_a[f][k][2] - fk_a[f][0][2]);
        const Eigen::Vector3d p = bodies::body_to_world_rotation() * about + pelvis;
        for (int d = 0; d < 3; ++d) {
          pj.push_back(j_a[f][k][d]);
          pfk.push_back(p[d]);
        }
      }
    }
    const size_t F = static_cast<size_t>(frames);
    const npy::Array& fps = npy::require(motion, "fps", name);
    npy::save_npz(
        run.out / (name + ".npz"),
        {{"poses", npy::Array::from_double({F, 72}, poses)},
         {"trans", npy::Array::from_double({F, 3}, trans)},
         {"betas", npy::Array::from_double({static_cast<size_t>(body.num_betas())},
                                           std::vector<double>(static_cast<size_t>(body.num_betas()), 0.0))},
         {"joints", npy::Array::from_double({F, 24, 3}, pj)},
         {"joints_fk", npy::Array::from_double({F, 24, 3}, pfk)},
         {"fps", npy::Array::from_double({}, fps.as_double())},
         {"frames", npy::Array::from_int64({}, {frames})}});
    ++s.sequences;
    s.frames += frames;
  }
  s.seconds = seconds_since(t0);
  return s;
}

double inference_frames_per_second(const capture::TrainConfig& c, int threads, double min_seconds,
                                   const std::string& device_name) {
  at::set_num_threads(std::max(1, threads));
  keep_freed_memory();
  const torch::Device device = resolve_device(device_name);
  torch::NoGradGuard no_grad;
  torch::manual_seed(c.seed);
  const CaptureNet model(c);
  model.module().to(device);
  model.module().eval();
  const torch::Tensor points = (torch::randn({c.batch, c.window, c.points, 3}) * 0.3).to(device);
  // The joints back on the host: the wait for an asynchronous device is part of the time.
  const auto run_once = [&] { return model.forward(points).joints.to(torch::kCPU); };
  run_once();  // warm-up
  int64_t frames = 0;
  const auto t0 = std::chrono::steady_clock::now();
  do {
    run_once();
    frames += static_cast<int64_t>(c.batch) * c.window;
  } while (seconds_since(t0) < min_seconds);
  return static_cast<double>(frames) / seconds_since(t0);
}

}  // namespace bml::capture_torch
