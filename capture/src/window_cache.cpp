#include "bml/capture/window_cache.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "bml/core/hash.hpp"
#include "bml/core/log.hpp"
#include "bml/core/npy.hpp"

namespace bml::capture {
namespace fs = std::filesystem;

namespace {

// Bump when the meaning or layout of a cached window changes.
constexpr int kCacheFormat = 2;  // 2: sensor-aligned root rotation

std::string exact(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// Per-window arrays of one sequence, stacked on a leading window axis.
template <class T>
std::vector<T> stack(const std::vector<Window>& windows, std::vector<T> Window::*member) {
  std::vector<T> out;
  for (const Window& w : windows) out.insert(out.end(), (w.*member).begin(), (w.*member).end());
  return out;
}

template <class T>
std::vector<int64_t> widen(const std::vector<T>& v) {
  return std::vector<int64_t>(v.begin(), v.end());
}

npy::Archive to_archive(const std::vector<Window>& windows, const std::string& key) {
  npy::Archive a;
  npy::Array k;
  k.dtype = "|u1";
  k.shape = {key.size()};
  k.bytes.assign(key.begin(), key.end());
  a["key"] = std::move(k);
  const size_t w = windows.size();
  std::vector<int64_t> starts;
  for (const Window& win : windows) starts.push_back(win.start);
  a["starts"] = npy::Array::from_int64({w}, starts);
  if (w == 0) return a;
  const Window& f = windows.front();
  const size_t t = static_cast<size_t>(f.frames), n = static_cast<size_t>(f.points_per_frame);
  a["points"] = npy::Array::from_float({w, t, n, 3}, stack(windows, &Window::points));
  a["valid"] = npy::Array::from_int64({w, t}, widen(stack(windows, &Window::valid)));
  a["dropped"] = npy::Array::from_int64({w, t}, widen(stack(windows, &Window::dropped)));
  a["padded"] = npy::Array::from_int64({w, t}, widen(stack(windows, &Window::padded)));
  a["frame_index"] = npy::Array::from_int64({w, t}, widen(stack(windows, &Window::frame_index)));
  a["raw_points"] = npy::Array::from_int64({w, t}, widen(stack(windows, &Window::raw_points)));
  a["offset"] = npy::Array::from_float({w, t, 3}, stack(windows, &Window::offset));
  a["joints"] = npy::Array::from_float({w, t, 24, 3}, stack(windows, &Window::joints));
  a["poses"] = npy::Array::from_float({w, t, 24, 3}, stack(windows, &Window::poses));
  a["trans"] = npy::Array::from_float({w, t, 3}, stack(windows, &Window::trans));
  a["betas"] = npy::Array::from_float({w, f.betas.size()}, stack(windows, &Window::betas));
  a["occlusion"] = npy::Array::from_float({w, t}, stack(windows, &Window::occlusion));
  for (size_t l = 0; l < f.targets.size(); ++l) {
    std::vector<double> v;
    for (const Window& x : windows)
      v.insert(v.end(), x.targets[l].data(), x.targets[l].data() + x.targets[l].size());
    a["targets_" + std::to_string(l)] = npy::Array::from_double(
        {w, static_cast<size_t>(f.targets[l].rows()), static_cast<size_t>(f.targets[l].cols())}, v);
  }
  return a;
}

// The windows of one cached sequence; InputError when the archive does not match `key` or `expect`.
std::vector<Window> from_archive(const fs::path& path, const std::string& key, const std::string& sequence,
                                 const std::vector<int>& expect_starts, const WindowOptions& o, int levels) {
  const npy::Archive a = npy::load_npz(path);
  const std::string origin = path.string();
  const npy::Array& k = npy::require(a, "key", origin);
  if (k.dtype != "|u1" || std::string(k.bytes.begin(), k.bytes.end()) != key)
    throw InputError(origin + ": cache key differs");
  const std::vector<int64_t> starts = npy::require(a, "starts", origin).as_int64();
  if (starts != std::vector<int64_t>(expect_starts.begin(), expect_starts.end()))
    throw InputError(origin + ": window starts differ");
  const long w = static_cast<long>(starts.size()), t = o.frames, n = o.sampling.points;
  std::vector<Window> out(static_cast<size_t>(w));
  if (w == 0) return out;
  const auto floats = [&](const char* name, const std::vector<long>& shape) {
    const npy::Array& array = npy::require(a, name, origin);
    array.require_shape(shape);
    const std::vector<double> d = array.as_double(npy::Finite::kAllow);
    return std::vector<float>(d.begin(), d.end());
  };
  const auto ints = [&](const char* name) {
    const npy::Array& array = npy::require(a, name, origin);
    array.require_shape({w, t});
    return array.as_int64();
  };
  const std::vector<float> points = floats("points", {w, t, n, 3}), offset = floats("offset", {w, t, 3}),
                           joints = floats("joints", {w, t, 24, 3}), poses = floats("poses", {w, t, 24, 3}),
                           trans = floats("trans", {w, t, 3}), betas = floats("betas", {w, -1}),
                           occlusion = floats("occlusion", {w, t});
  const std::vector<int64_t> valid = ints("valid"), dropped = ints("dropped"), padded = ints("padded"),
                             frame_index = ints("frame_index"), raw_points = ints("raw_points");
  std::vector<std::vector<double>> targets;
  std::vector<long> target_rows;
  for (int l = 0; l < levels; ++l) {
    const npy::Array& array = npy::require(a, "targets_" + std::to_string(l), origin);
    array.require_shape({w, -1, 24 * 9});
    targets.push_back(array.as_double(npy::Finite::kAllow));
    target_rows.push_back(static_cast<long>(array.shape[1]));
  }
  const size_t nb = betas.size() / static_cast<size_t>(w);
  // Slice [i * len, (i + 1) * len) of a stacked array.
  const auto slice = [](const auto& v, size_t i, size_t len) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    return std::vector<T>(v.begin() + static_cast<long>(i * len),
                          v.begin() + static_cast<long>((i + 1) * len));
  };
  const auto narrow = [](const std::vector<int64_t>& v, auto zero) {
    return std::vector<decltype(zero)>(v.begin(), v.end());
  };
  const size_t tt = static_cast<size_t>(t), nn = static_cast<size_t>(n);
  for (size_t i = 0; i < static_cast<size_t>(w); ++i) {
    Window& x = out[i];
    x.sequence = sequence;
    x.start = static_cast<int>(starts[i]);
    x.frames = o.frames;
    x.points_per_frame = o.sampling.points;
    x.canonical_azimuth = o.canonical_azimuth;
    x.points = slice(points, i, tt * nn * 3);
    x.valid = narrow(slice(valid, i, tt), uint8_t{});
    x.dropped = narrow(slice(dropped, i, tt), uint8_t{});
    x.padded = narrow(slice(padded, i, tt), uint8_t{});
    x.frame_index = narrow(slice(frame_index, i, tt), int32_t{});
    x.raw_points = narrow(slice(raw_points, i, tt), int32_t{});
    x.offset = slice(offset, i, tt * 3);
    x.joints = slice(joints, i, tt * 72);
    x.poses = slice(poses, i, tt * 72);
    x.trans = slice(trans, i, tt * 3);
    x.betas = slice(betas, i, nb);
    x.occlusion = slice(occlusion, i, tt);
    for (size_t l = 0; l < targets.size(); ++l) {
      const long rows = target_rows[l];
      const std::vector<double>& d = targets[l];
      Trajectory m(rows, 24 * 9);
      std::copy(d.begin() + static_cast<long>(i) * rows * 24 * 9,
                d.begin() + static_cast<long>(i + 1) * rows * 24 * 9, m.data());
      x.targets.push_back(std::move(m));
    }
  }
  return out;
}

// Appends one window's array to `out`, checking that every window has the same length.
template <class V>
void append(std::vector<float>& out, const V& v, size_t expect, const char* name) {
  if (v.size() != expect)
    throw std::invalid_argument(std::string("assemble_batch: windows differ in ") + name);
  out.insert(out.end(), v.begin(), v.end());
}

}  // namespace

std::string cache_key_text(const WindowDataset& dataset) {
  const WindowOptions& o = dataset.options();
  std::ostringstream s;
  s << "bmlicap-windows " << kCacheFormat << "\n"
    << "manifest_sha256 " << sha256_hex(dataset.manifest_text()) << "\n"
    << "frames " << o.frames << "\nstride " << o.stride << "\npad_tail " << o.pad_tail << "\n"
    << "points " << o.sampling.points << "\nsampling " << static_cast<int>(o.sampling.method) << "\n"
    << "skip_near_origin " << o.sampling.skip_near_origin << "\n"
    << "drop_fill " << static_cast<int>(o.drop_fill) << "\ncentering " << static_cast<int>(o.centering)
    << "\n"
    << "centroid_sigma " << exact(o.centroid_sigma) << "\nseed " << o.seed << "\n"
    << "levels.frames " << o.levels.frames << "\nlevels.strides";
  for (int st : o.levels.strides) s << " " << st;
  const TadOptions& tad = o.levels.tad;
  s << "\nlevels.handles_as_offsets " << o.levels.handles_as_offsets << "\nlevels.fit "
    << static_cast<int>(o.levels.fit) << "\n"
    << "tad " << tad.frame_samples_only << " " << tad.samples_per_frame << " " << exact(tad.ridge) << " "
    << tad.clamp_negative_arms << " " << exact(tad.zero_tangent) << " " << exact(tad.det_tolerance) << "\n";
  // Written only when on, so the keys of earlier caches stay valid.
  if (o.canonical_azimuth) s << "canonical_azimuth 1\n";
  return s.str();
}

std::string cache_key(const WindowDataset& dataset) {
  return sha256_hex(cache_key_text(dataset)).substr(0, 16);
}

Batch assemble_batch(const std::vector<Window>& windows, const std::vector<size_t>& indices) {
  Batch b;
  b.windows = indices;
  const int64_t bs = static_cast<int64_t>(indices.size());
  for (size_t i : indices)
    if (i >= windows.size())
      throw std::invalid_argument("assemble_batch: window " + std::to_string(i) + " of " +
                                  std::to_string(windows.size()));
  if (indices.empty()) return b;
  const Window& f = windows[indices.front()];
  const int64_t t = f.frames, n = f.points_per_frame, nb = static_cast<int64_t>(f.betas.size());
  const size_t tt = static_cast<size_t>(t);
  b.points.shape = {bs, t, n, 3};
  b.valid.shape = b.padded.shape = b.occlusion.shape = {bs, t};
  b.offset.shape = b.trans.shape = {bs, t, 3};
  b.joints.shape = b.poses.shape = {bs, t, 24, 3};
  b.betas.shape = {bs, nb};
  b.targets.resize(f.targets.size());
  for (size_t l = 0; l < f.targets.size(); ++l) b.targets[l].shape = {bs, f.targets[l].rows(), 24, 9};
  for (size_t i : indices) {
    const Window& w = windows[i];
    append(b.points.data, w.points, tt * static_cast<size_t>(n) * 3, "points");
    append(b.valid.data, w.valid, tt, "frames");
    append(b.padded.data, w.padded, tt, "frames");
    append(b.occlusion.data, w.occlusion, tt, "frames");
    append(b.offset.data, w.offset, tt * 3, "frames");
    append(b.trans.data, w.trans, tt * 3, "frames");
    append(b.joints.data, w.joints, tt * 72, "frames");
    append(b.poses.data, w.poses, tt * 72, "frames");
    append(b.betas.data, w.betas, static_cast<size_t>(nb), "betas");
    if (w.targets.size() != f.targets.size())
      throw std::invalid_argument("assemble_batch: windows differ in levels");
    for (size_t l = 0; l < w.targets.size(); ++l) {
      const Trajectory& m = w.targets[l];
      if (m.rows() != f.targets[l].rows() || m.cols() != 24 * 9)
        throw std::invalid_argument("assemble_batch: windows differ in level " + std::to_string(l));
      b.targets[l].data.insert(b.targets[l].data.end(), m.data(), m.data() + m.size());
    }
  }
  return b;
}

WindowCache::WindowCache(const WindowDataset& dataset, const CacheOptions& options)
    : seed_(dataset.options().seed) {
  const auto t0 = std::chrono::steady_clock::now();
  const size_t seqs = dataset.sequences().size();
  const WindowOptions& o = dataset.options();
  const std::string key_text = cache_key_text(dataset);
  fs::path key_dir;
  if (!options.dir.empty()) {
    key_dir = options.dir / cache_key(dataset);
    std::error_code ec;
    fs::create_directories(key_dir, ec);
    if (ec) throw RuntimeError(key_dir.string() + ": cannot create cache directory: " + ec.message());
    const fs::path key_file = key_dir / "key.txt";
    if (!fs::exists(key_file, ec)) write_file_atomic(key_file, key_text);
  }

  std::vector<std::vector<Window>> per_seq(seqs);
  std::atomic<size_t> hits{0}, misses{0};
  const int levels = static_cast<int>(o.levels.strides.size());
  const auto load_one = [&](size_t i) {
    const std::string& name = dataset.sequences()[i];
    const std::vector<int> starts =
        window_starts(dataset.sequence_frames()[i], o.frames, o.stride, o.pad_tail);
    const fs::path file = key_dir.empty() ? fs::path() : key_dir / (name + ".npz");
    std::error_code ec;
    if (!file.empty() && fs::is_regular_file(file, ec)) {
      try {
        per_seq[i] = from_archive(file, key_text, name, starts, o, levels);
        ++hits;
        return;
      } catch (const InputError& e) {
        spdlog::warn("window cache: {} (reloading)", e.what());
      } catch (const RuntimeError& e) {
        spdlog::warn("window cache: {} (reloading)", e.what());
      }
    }
    per_seq[i] = dataset.load_sequence(static_cast<int>(i));
    ++misses;
    if (file.empty()) return;
    try {
      npy::save_npz(file, to_archive(per_seq[i], key_text));
    } catch (const RuntimeError& e) {
      spdlog::warn("window cache: cannot write {}: {}", file.string(), e.what());
    }
  };
  if (options.threads > 0) {
    tbb::task_arena arena(options.threads);
    arena.execute([&] { tbb::parallel_for(size_t{0}, seqs, load_one); });
  } else {
    tbb::parallel_for(size_t{0}, seqs, load_one);
  }

  for (auto& v : per_seq)
    for (Window& w : v) windows_.push_back(std::move(w));
  stats_.sequences = seqs;
  stats_.hits = hits;
  stats_.misses = misses;
  stats_.windows = windows_.size();
  stats_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

namespace {

// The windows with at least min_visible of their frames holding points, in cache order.
std::vector<size_t> visible_windows(const std::vector<Window>& windows, double min_visible) {
  std::vector<size_t> kept;
  for (size_t i = 0; i < windows.size(); ++i)
    if (min_visible <= 0 || visible_fraction(windows[i]) >= min_visible) kept.push_back(i);
  return kept;
}

}  // namespace

size_t WindowCache::count_visible(double min_visible) const {
  return visible_windows(windows_, min_visible).size();
}

std::vector<std::vector<size_t>> WindowCache::epoch_batches(uint64_t epoch, size_t batch_size, bool drop_last,
                                                            double min_visible) const {
  if (batch_size == 0) throw std::invalid_argument("epoch_batches: batch_size must be positive");
  const std::vector<size_t> kept = visible_windows(windows_, min_visible);
  const std::vector<size_t> order = epoch_order(kept.size(), seed_, epoch);
  std::vector<std::vector<size_t>> out;
  for (size_t i = 0; i < order.size(); i += batch_size) {
    const size_t end = std::min(order.size(), i + batch_size);
    if (drop_last && end - i < batch_size) break;
    std::vector<size_t> chunk;
    for (size_t k = i; k < end; ++k) chunk.push_back(kept[order[k]]);
    out.push_back(std::move(chunk));
  }
  return out;
}

}  // namespace bml::capture
