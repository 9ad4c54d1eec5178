#include "bml/capture/window_dataset.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <bml/bodies/frames.hpp>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <utility>

#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "bml/core/manifest.hpp"
#include "bml/core/npy.hpp"
#include "bml/core/rng.hpp"
#include "bml/dataset/pcd_io.hpp"

namespace bml::capture {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr int kJoints = 24;
constexpr size_t kPrefixLength = 4;  // "seq_"

// Throws InputError for options the dataset cannot use; returns them unchanged.
WindowOptions validated(WindowOptions o) {
  if (o.frames < 1) throw InputError("window options: frames must be >= 1, got " + std::to_string(o.frames));
  if (o.stride < 1) throw InputError("window options: stride must be >= 1, got " + std::to_string(o.stride));
  if (o.sampling.points < 1)
    throw InputError("window options: points must be >= 1, got " + std::to_string(o.sampling.points));
  if (!(o.centroid_sigma >= 0))
    throw InputError("window options: centroid_sigma must be >= 0, got " + std::to_string(o.centroid_sigma));
  if (o.levels.frames != o.frames)
    throw InputError("window options: levels.frames (" + std::to_string(o.levels.frames) +
                     ") must equal frames (" + std::to_string(o.frames) + ")");
  return o;
}

// The xyz of a PCD as rows.
Points read_xyz(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path.string() + ": missing (listed in manifest.json)");
  const dataset::PointCloud cloud = dataset::read_pcd(path);
  Points p(static_cast<Eigen::Index>(cloud.size()), 3);
  for (size_t i = 0; i < cloud.size(); ++i)
    p.row(static_cast<Eigen::Index>(i)) << cloud.x[i], cloud.y[i], cloud.z[i];
  return p;
}

// The arrays of motion.npz a window needs, checked against the frame count.
struct Motion {
  std::vector<double> poses, trans, betas, joints, occlusion;
  std::vector<int64_t> dropped;
  Eigen::Matrix3d sensor_from_body = Eigen::Matrix3d::Identity();
};

Motion read_motion(const fs::path& path, int frames) {
  const npy::Archive a = npy::load_npz(path);
  const std::string origin = path.string();
  const long f = frames;
  Motion m;
  // Per-frame arrays must hold one row per human/ frame.
  const auto get = [&](const char* name, const std::vector<long>& shape) -> const npy::Array& {
    const npy::Array& array = npy::require(a, name, origin);
    if (shape.front() == f && !array.shape.empty() && static_cast<long>(array.shape[0]) != f)
      throw InputError(origin + ": " + name + " has " + std::to_string(array.shape[0]) +
                       " frames but human/ holds " + std::to_string(frames));
    array.require_shape(shape);
    return array;
  };
  m.poses = get("poses", {f, 3 * kJoints}).as_double();
  m.trans = get("trans", {f, 3}).as_double();
  m.betas = get("betas", {-1}).as_double();
  m.joints = get("joints", {f, kJoints, 3}).as_double();
  m.occlusion = get("occlusion", {f}).as_double(npy::Finite::kAllow);
  m.dropped = get("dropped", {f}).as_int64();
  const Eigen::Matrix4d ws = motion_transform(a, "world_from_sensor", origin);
  const Eigen::Matrix4d wb = motion_transform(a, "world_from_body", origin);
  m.sensor_from_body = ws.topLeftCorner<3, 3>().transpose() * wb.topLeftCorner<3, 3>();
  return m;
}

// "DIR/manifest.json: what".
[[noreturn]] void manifest_error(const fs::path& dir, const std::string& what) {
  throw InputError((dir / "manifest.json").string() + ": " + what);
}

}  // namespace

Eigen::Matrix4d motion_transform(const npy::Archive& motion, const std::string& key,
                                 const std::string& origin) {
  const npy::Array& a = npy::require(motion, key, origin);
  a.require_shape({4, 4});
  const std::vector<double> v = a.as_double();
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = v[static_cast<size_t>(4 * r + c)];
  return m;
}

uint64_t sequence_number(const std::string& name) {
  const bool ok =
      name.size() > kPrefixLength && name.compare(0, kPrefixLength, "seq_") == 0 &&
      std::all_of(name.begin() + kPrefixLength, name.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (!ok || name.size() > kPrefixLength + 18)
    throw InputError("sequence name '" + name + "': expected seq_NNNNNN");
  return std::stoull(name.substr(kPrefixLength));
}

std::vector<int> window_starts(int sequence_frames, int frames, int stride, bool pad_tail) {
  std::vector<int> starts;
  if (frames < 1 || stride < 1) return starts;
  int s = 0;
  for (; s + frames <= sequence_frames; s += stride) starts.push_back(s);
  if (pad_tail && s < sequence_frames) starts.push_back(s);
  return starts;
}

double view_yaw(const float* offset) {
  if (offset[0] == 0.0f && offset[1] == 0.0f) return 0.0;
  return std::atan2(static_cast<double>(offset[1]), static_cast<double>(offset[0]));
}

Eigen::Matrix3d view_root_turn(double yaw) {
  const Eigen::Matrix3d r_wb = bodies::body_to_world_rotation();
  return r_wb.transpose() * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * r_wb;
}

void uncentre_frame(const Window& window, int t, const float* joints, float* sensor_joints,
                    Eigen::Matrix3d& root) {
  const float* offset = &window.offset.at(static_cast<size_t>(t) * 3);
  const double yaw = window.canonical_azimuth ? view_yaw(offset) : 0.0;
  const Eigen::Matrix3d rz = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (int j = 0; j < kJoints; ++j) {
    const Eigen::Vector3d p = rz * Eigen::Vector3d(joints[3 * j], joints[3 * j + 1], joints[3 * j + 2]);
    for (int c = 0; c < 3; ++c) sensor_joints[3 * j + c] = static_cast<float>(p[c] + double{offset[c]});
  }
  if (window.canonical_azimuth) root = view_root_turn(yaw) * root;
}

double visible_fraction(const Window& window) {
  if (window.valid.empty()) return 0.0;
  const auto n = std::count_if(window.valid.begin(), window.valid.end(), [](uint8_t v) { return v != 0; });
  return static_cast<double>(n) / static_cast<double>(window.valid.size());
}

std::vector<size_t> epoch_order(size_t count, uint64_t seed, uint64_t epoch) {
  std::vector<size_t> order(count);
  for (size_t i = 0; i < count; ++i) order[i] = i;
  Stream stream(seed, epoch, "capture/epoch_order");
  // Fisher-Yates, back to front.
  for (size_t i = count; i > 1; --i) std::swap(order[i - 1], order[stream.below(i)]);
  return order;
}

Eigen::MatrixXd smooth_centroids(const Eigen::MatrixXd& centroids, const std::vector<uint8_t>& has_points,
                                 double sigma) {
  const Eigen::Index t_count = centroids.rows();
  Eigen::MatrixXd filled = Eigen::MatrixXd::Zero(t_count, 3);
  std::vector<Eigen::Index> known;
  for (Eigen::Index t = 0; t < t_count; ++t)
    if (has_points[static_cast<size_t>(t)]) known.push_back(t);
  if (known.empty()) return filled;
  // Gaps: linear between the neighbouring frames with points, held beyond the first and last.
  size_t next = 0;
  for (Eigen::Index t = 0; t < t_count; ++t) {
    while (next < known.size() && known[next] < t) ++next;
    if (next < known.size() && known[next] == t) {
      filled.row(t) = centroids.row(t);
    } else if (next == 0) {
      filled.row(t) = centroids.row(known.front());
    } else if (next == known.size()) {
      filled.row(t) = centroids.row(known.back());
    } else {
      const Eigen::Index a = known[next - 1], b = known[next];
      const double u = static_cast<double>(t - a) / static_cast<double>(b - a);
      filled.row(t) = (1 - u) * centroids.row(a) + u * centroids.row(b);
    }
  }
  if (sigma <= 0) return filled;
  // Gaussian over the window, renormalised at the edges; sigma = infinity gives equal weights.
  Eigen::MatrixXd out(t_count, 3);
  for (Eigen::Index t = 0; t < t_count; ++t) {
    Eigen::RowVector3d sum = Eigen::RowVector3d::Zero();
    double wsum = 0;
    for (Eigen::Index u = 0; u < t_count; ++u) {
      const double d = static_cast<double>(u - t) / sigma;
      const double w = std::exp(-0.5 * d * d);
      sum += w * filled.row(u);
      wsum += w;
    }
    out.row(t) = sum / wsum;
  }
  return out;
}

WindowDataset::WindowDataset(fs::path dir, WindowOptions options, Split split)
    : dir_(std::move(dir)), options_(validated(std::move(options))), builder_(options_.levels) {
  std::error_code ec;
  if (!fs::is_directory(dir_, ec)) throw InputError(dir_.string() + ": not a directory");
  if (!fs::is_regular_file(dir_ / "manifest.json", ec))
    throw InputError(
        dir_.string() +
        ": not a finished bmlicap dataset (no manifest.json; generation unfinished or wrong path)");
  manifest_text_ = read_file(dir_ / "manifest.json", uint64_t{1} << 30);
  const Manifest manifest = Manifest::read(dir_);

  // Split membership from metadata.splits.
  std::set<std::string> names;
  try {
    const json meta = json::parse(manifest.metadata_json);
    if (!meta.contains("splits")) manifest_error(dir_, "metadata has no splits (not a bmlicap dataset?)");
    const json& splits = meta.at("splits");
    for (const char* key : {"train", "val"}) {
      const bool wanted = split == Split::kAll || (split == Split::kTrain) == (std::string(key) == "train");
      if (!splits.contains(key)) manifest_error(dir_, std::string("metadata.splits has no '") + key + "'");
      if (wanted)
        for (const auto& n : splits.at(key)) names.insert(n.get<std::string>());
    }
  } catch (const json::exception& e) {
    manifest_error(dir_, std::string("metadata.splits: ") + e.what());
  }
  sequences_.assign(names.begin(), names.end());

  // Frames per sequence: its human/NNNNNN.pcd entries in the manifest.
  std::map<std::string, std::vector<int>> human;
  for (const ManifestEntry& f : manifest.files) {
    const size_t slash = f.path.find('/');
    if (slash == std::string::npos) continue;
    const std::string seq = f.path.substr(0, slash), rest = f.path.substr(slash + 1);
    if (!names.count(seq) || rest.size() != 16 || rest.compare(0, 6, "human/") != 0 ||
        rest.compare(12, 4, ".pcd") != 0)
      continue;
    const std::string digits = rest.substr(6, 6);
    if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) continue;
    human[seq].push_back(std::stoi(digits));
  }
  for (size_t i = 0; i < sequences_.size(); ++i) {
    const std::string& name = sequences_[i];
    sequence_number(name);
    std::vector<int>& idx = human[name];
    if (idx.empty())
      manifest_error(dir_, name + " lists no human/*.pcd files (generated with output.human_pcd: false?)");
    std::sort(idx.begin(), idx.end());
    for (size_t k = 0; k < idx.size(); ++k)
      if (idx[k] != static_cast<int>(k))
        manifest_error(dir_, name + ": human/ frames are not 0.." + std::to_string(idx.size() - 1));
    frames_.push_back(static_cast<int>(idx.size()));
    for (int s : window_starts(frames_.back(), options_.frames, options_.stride, options_.pad_tail))
      windows_.push_back({static_cast<int>(i), s});
  }
}

std::vector<size_t> WindowDataset::epoch_order(uint64_t epoch) const {
  return capture::epoch_order(windows_.size(), options_.seed, epoch);
}

std::vector<Window> WindowDataset::load_sequence(int sequence) const {
  return load_windows(sequence, window_starts(frames_.at(static_cast<size_t>(sequence)), options_.frames,
                                              options_.stride, options_.pad_tail));
}

Window WindowDataset::load(size_t window) const {
  const WindowRef& ref = windows_.at(window);
  return load_windows(ref.sequence, {ref.start}).front();
}

std::vector<Window> WindowDataset::load_windows(int sequence, const std::vector<int>& starts) const {
  const std::string& name = sequences_.at(static_cast<size_t>(sequence));
  const int f_count = frames_[static_cast<size_t>(sequence)];
  const fs::path seq_dir = dir_ / name;
  const Motion motion = read_motion(seq_dir / "motion.npz", f_count);
  const uint64_t seq_number = sequence_number(name);
  const int t_count = options_.frames, n = options_.sampling.points;

  // The frames any window touches, read in parallel.
  std::vector<uint8_t> needed(static_cast<size_t>(f_count), 0);
  for (int s : starts)
    for (int t = 0; t < t_count; ++t) needed[static_cast<size_t>(std::min(s + t, f_count - 1))] = 1;
  std::vector<Points> raw(static_cast<size_t>(f_count));
  tbb::parallel_for(0, f_count, [&](int f) {
    if (!needed[static_cast<size_t>(f)]) return;
    char file[16];
    std::snprintf(file, sizeof file, "%06d.pcd", f);
    raw[static_cast<size_t>(f)] = read_xyz(seq_dir / "human" / file);
  });

  std::vector<Window> out(starts.size());
  tbb::parallel_for(size_t{0}, starts.size(), [&](size_t w) {
    const int start = starts[w];
    Window& win = out[w];
    win.sequence = name;
    win.start = start;
    win.frames = t_count;
    win.points_per_frame = n;
    win.canonical_azimuth = options_.canonical_azimuth;
    const size_t tn = static_cast<size_t>(t_count);
    win.valid.assign(tn, 0);
    win.dropped.assign(tn, 0);
    win.padded.assign(tn, 0);
    win.frame_index.assign(tn, 0);
    win.raw_points.assign(tn, 0);

    // Sampling and raw centroids of the frames with points (sensor frame).
    std::vector<SampledPoints> sampled(tn);
    Eigen::MatrixXd centroid = Eigen::MatrixXd::Zero(t_count, 3);
    const Stream base = Stream(options_.seed, seq_number, "capture/points").sub(static_cast<uint64_t>(start));
    for (int t = 0; t < t_count; ++t) {
      const int f = std::min(start + t, f_count - 1);
      const Points& p = raw[static_cast<size_t>(f)];
      win.frame_index[t] = f;
      win.padded[t] = start + t >= f_count;
      win.dropped[t] = motion.dropped[static_cast<size_t>(f)] != 0;
      win.raw_points[t] = static_cast<int32_t>(p.rows());
      win.valid[t] = !win.dropped[t] && p.rows() > 0;
      if (!win.valid[t]) continue;
      // Keyed by the sequence frame, so a padded repeat draws the same points.
      Stream stream = base.sub(static_cast<uint64_t>(f));
      sampled[t] = sample_points(p, options_.sampling, stream);
      centroid.row(t) = p.cast<double>().colwise().mean();
    }

    // Offsets per frame (sensor frame), rounded to float once: the canonical values.
    Eigen::MatrixXd offset = Eigen::MatrixXd::Zero(t_count, 3);
    if (options_.centering == Centering::kPointsCentroid) {
      offset = smooth_centroids(centroid, win.valid, options_.centroid_sigma);
    } else if (options_.centering == Centering::kGtPelvis) {
      for (int t = 0; t < t_count; ++t)
        for (int c = 0; c < 3; ++c)
          offset(t, c) = motion.joints[static_cast<size_t>(win.frame_index[t]) * kJoints * 3 + c];
    }
    win.offset.resize(tn * 3);
    for (int t = 0; t < t_count; ++t)
      for (int c = 0; c < 3; ++c) {
        win.offset[static_cast<size_t>(t) * 3 + c] = static_cast<float>(offset(t, c));
        offset(t, c) = win.offset[static_cast<size_t>(t) * 3 + c];
      }

    // Per frame, the turn into the canonical azimuth (identity without canonical_azimuth).
    std::vector<Eigen::Matrix3d> turn(tn, Eigen::Matrix3d::Identity());
    if (options_.canonical_azimuth)
      for (size_t t = 0; t < tn; ++t)
        turn[t] =
            Eigen::AngleAxisd(-view_yaw(&win.offset[t * 3]), Eigen::Vector3d::UnitZ()).toRotationMatrix();

    // Points, placeholders filled per drop_fill.
    win.points.assign(tn * static_cast<size_t>(n) * 3, 0.0f);
    for (int t = 0; t < t_count; ++t) {
      int src = t;
      if (!win.valid[t]) {
        src = -1;
        if (options_.drop_fill == DropFill::kRepeatPrevious) {
          for (int u = t - 1; u >= 0 && src < 0; --u)
            if (win.valid[u]) src = u;
          for (int u = t + 1; u < t_count && src < 0; ++u)
            if (win.valid[u]) src = u;
        }
        if (src < 0) continue;
      }
      const Points& p = sampled[static_cast<size_t>(src)].points;
      float* dst = win.points.data() + static_cast<size_t>(t) * static_cast<size_t>(n) * 3;
      const Eigen::Matrix3d& r = turn[static_cast<size_t>(t)];
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d q = r * (p.row(i).cast<double>() - offset.row(t)).transpose();
        for (int c = 0; c < 3; ++c) dst[i * 3 + c] = static_cast<float>(q[c]);
      }
    }

    // Ground truth and targets, joints in the centred sensor frame.
    Trajectory joints(t_count, 3 * kJoints);
    win.joints.resize(tn * kJoints * 3);
    win.poses.resize(tn * kJoints * 3);
    win.trans.resize(tn * 3);
    win.occlusion.resize(tn);
    for (int t = 0; t < t_count; ++t) {
      const size_t f = static_cast<size_t>(win.frame_index[t]);
      const Eigen::Matrix3d& turned = turn[static_cast<size_t>(t)];
      for (int j = 0; j < kJoints; ++j) {
        const size_t at = f * kJoints * 3 + static_cast<size_t>(j) * 3;
        const Eigen::Vector3d q =
            turned * (Eigen::Vector3d(motion.joints[at], motion.joints[at + 1], motion.joints[at + 2]) -
                      offset.row(t).transpose());
        for (int c = 0; c < 3; ++c) joints(t, 3 * j + c) = q[c];
      }
      for (int k = 0; k < 3 * kJoints; ++k) {
        win.joints[static_cast<size_t>(t) * kJoints * 3 + static_cast<size_t>(k)] =
            static_cast<float>(joints(t, k));
        win.poses[static_cast<size_t>(t) * kJoints * 3 + static_cast<size_t>(k)] =
            static_cast<float>(motion.poses[f * kJoints * 3 + static_cast<size_t>(k)]);
      }
      // The root rotation in the sensor-aligned body frame (bodies/frames.hpp).
      float* root = &win.poses[static_cast<size_t>(t) * kJoints * 3];
      const Eigen::Vector3d aa(root[0], root[1], root[2]);
      const double angle = aa.norm();
      const Eigen::Matrix3d r =
          angle > 0 ? Eigen::AngleAxisd(angle, aa / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
      const Eigen::AngleAxisd aligned(bodies::root_to_sensor_aligned(turned * motion.sensor_from_body, r));
      for (int c = 0; c < 3; ++c) root[c] = static_cast<float>(aligned.angle() * aligned.axis()[c]);
      for (int c = 0; c < 3; ++c)
        win.trans[static_cast<size_t>(t) * 3 + c] =
            static_cast<float>(motion.trans[f * 3 + static_cast<size_t>(c)]);
      win.occlusion[t] = static_cast<float>(motion.occlusion[f]);
    }
    win.betas.assign(motion.betas.begin(), motion.betas.end());
    win.targets = builder_.targets(joints);
  });
  return out;
}

}  // namespace bml::capture
