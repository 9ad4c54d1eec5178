#include "bml/capture_torch/point_ops.hpp"

#include <ATen/Dispatch.h>
#include <ATen/Parallel.h>

#include <string>

#include "bml/core/error.hpp"

namespace bml::capture_torch {
namespace {

constexpr double kNearOrigin = 1e-3;
constexpr double kFarInit = 1e10;

void check_cloud(const torch::Tensor& xyz, const char* what) {
  if (!xyz.defined() || xyz.dim() != 3 || xyz.size(2) != 3) {
    throw InputError(std::string(what) + ": clouds must be (B, N, 3)");
  }
  if (!at::isFloatingType(xyz.scalar_type())) throw InputError(std::string(what) + ": needs floating point");
}

void check_fps(const torch::Tensor& xyz, int64_t npoint) {
  check_cloud(xyz, "farthest_point_sample");
  if (npoint < 1 || npoint > xyz.size(1)) {
    throw InputError("farthest_point_sample: npoint " + std::to_string(npoint) + " not in [1, " +
                     std::to_string(xyz.size(1)) + "]");
  }
}

void check_ball(const torch::Tensor& xyz, const torch::Tensor& centers, double radius, int64_t nsample) {
  check_cloud(xyz, "ball_query");
  check_cloud(centers, "ball_query");
  if (centers.size(0) != xyz.size(0)) throw InputError("ball_query: batch sizes differ");
  if (nsample < 1 || !(radius >= 0.0)) throw InputError("ball_query: needs nsample >= 1 and radius >= 0");
}

// Squared norm with the summation order of the loops, so both paths agree bit for bit.
torch::Tensor squared_norm(const torch::Tensor& d) {
  auto x = d.select(-1, 0), y = d.select(-1, 1), z = d.select(-1, 2);
  return x * x + y * y + z * z;
}

}  // namespace

torch::Tensor farthest_point_sample(const torch::Tensor& xyz, int64_t npoint, bool skip_near_origin) {
  check_fps(xyz, npoint);
  if (xyz.device().is_cpu()) return farthest_point_sample_loop(xyz, npoint, skip_near_origin);
  return farthest_point_sample_tensor(xyz, npoint, skip_near_origin);
}

torch::Tensor ball_query(const torch::Tensor& xyz, const torch::Tensor& centers, double radius,
                         int64_t nsample) {
  check_ball(xyz, centers, radius, nsample);
  if (xyz.device().is_cpu() && centers.device().is_cpu())
    return ball_query_loop(xyz, centers, radius, nsample);
  return ball_query_tensor(xyz, centers, radius, nsample);
}

torch::Tensor farthest_point_sample_loop(const torch::Tensor& xyz, int64_t npoint, bool skip_near_origin) {
  check_fps(xyz, npoint);
  if (!xyz.device().is_cpu()) throw InputError("farthest_point_sample_loop: needs a CPU tensor");
  const auto cloud = xyz.detach().contiguous();
  const int64_t b = cloud.size(0), n = cloud.size(1);
  auto out = torch::zeros({b, npoint}, torch::kLong);
  int64_t* idx = out.data_ptr<int64_t>();
  AT_DISPATCH_FLOATING_TYPES(cloud.scalar_type(), "farthest_point_sample_loop", [&] {
    const scalar_t* base = cloud.data_ptr<scalar_t>();
    at::parallel_for(0, b, 1, [&](int64_t begin, int64_t end) {
      std::vector<scalar_t> dist(static_cast<size_t>(n));
      for (int64_t c = begin; c < end; ++c) {
        const scalar_t* p = base + c * n * 3;
        int64_t* sel = idx + c * npoint;
        std::fill(dist.begin(), dist.end(), static_cast<scalar_t>(kFarInit));
        int64_t last = 0;
        sel[0] = 0;
        for (int64_t j = 1; j < npoint; ++j) {
          const scalar_t lx = p[3 * last], ly = p[3 * last + 1], lz = p[3 * last + 2];
          int64_t best_i = 0;
          scalar_t best = -1;
          for (int64_t k = 0; k < n; ++k) {
            const scalar_t x = p[3 * k], y = p[3 * k + 1], z = p[3 * k + 2];
            if (skip_near_origin && x * x + y * y + z * z <= static_cast<scalar_t>(kNearOrigin)) continue;
            const scalar_t dx = x - lx, dy = y - ly, dz = z - lz;
            const scalar_t d = dx * dx + dy * dy + dz * dz;
            const scalar_t m = std::min(d, dist[k]);
            dist[k] = m;
            if (m > best) {
              best = m;
              best_i = k;
            }
          }
          last = best_i;
          sel[j] = last;
        }
      }
    });
  });
  return out.to(xyz.device());
}

torch::Tensor farthest_point_sample_tensor(const torch::Tensor& xyz, int64_t npoint, bool skip_near_origin) {
  check_fps(xyz, npoint);
  torch::NoGradGuard no_grad;
  const auto cloud = xyz.detach();
  const int64_t b = cloud.size(0);
  const auto opts = torch::TensorOptions().dtype(torch::kLong).device(cloud.device());
  auto out = torch::zeros({b, npoint}, opts);
  auto dist = torch::full({b, cloud.size(1)}, kFarInit, cloud.options());
  // Skipped points never win: they keep -1 against a best that starts at -1 and a strict '>'.
  torch::Tensor skipped;
  if (skip_near_origin) skipped = squared_norm(cloud) <= kNearOrigin;
  auto last = torch::zeros({b}, opts);
  const auto rows = torch::arange(b, opts);
  for (int64_t j = 1; j < npoint; ++j) {
    auto lp = cloud.index({rows, last}).unsqueeze(1);
    dist = torch::minimum(dist, squared_norm(cloud - lp));
    auto score = skip_near_origin ? dist.masked_fill(skipped, -1.0) : dist;
    // A cloud whose candidates are all skipped keeps index 0, as the loop does.
    auto best = std::get<0>(score.max(1));
    last = torch::where(best > -1.0, score.argmax(1), torch::zeros_like(last));
    out.select(1, j).copy_(last);
  }
  return out;
}

torch::Tensor ball_query_loop(const torch::Tensor& xyz, const torch::Tensor& centers, double radius,
                              int64_t nsample) {
  check_ball(xyz, centers, radius, nsample);
  if (!xyz.device().is_cpu() || !centers.device().is_cpu()) {
    throw InputError("ball_query_loop: needs CPU tensors");
  }
  const auto cloud = xyz.detach().contiguous();
  const auto ctr = centers.detach().to(cloud.scalar_type()).contiguous();
  const int64_t b = cloud.size(0), n = cloud.size(1), s = ctr.size(1);
  auto out = torch::zeros({b, s, nsample}, torch::kLong);
  int64_t* idx = out.data_ptr<int64_t>();
  AT_DISPATCH_FLOATING_TYPES(cloud.scalar_type(), "ball_query_loop", [&] {
    const scalar_t* pts = cloud.data_ptr<scalar_t>();
    const scalar_t* cs = ctr.data_ptr<scalar_t>();
    const scalar_t r2 = static_cast<scalar_t>(radius * radius);
    at::parallel_for(0, b * s, 16, [&](int64_t begin, int64_t end) {
      for (int64_t q = begin; q < end; ++q) {
        const scalar_t* p = pts + (q / s) * n * 3;
        const scalar_t cx = cs[3 * q], cy = cs[3 * q + 1], cz = cs[3 * q + 2];
        int64_t* slot = idx + q * nsample;
        int64_t count = 0;
        for (int64_t k = 0; k < n && count < nsample; ++k) {
          const scalar_t dx = p[3 * k] - cx, dy = p[3 * k + 1] - cy, dz = p[3 * k + 2] - cz;
          if (dx * dx + dy * dy + dz * dz < r2) {
            if (count == 0) std::fill(slot, slot + nsample, k);
            slot[count++] = k;
          }
        }
      }
    });
  });
  return out.to(xyz.device());
}

torch::Tensor ball_query_tensor(const torch::Tensor& xyz, const torch::Tensor& centers, double radius,
                                int64_t nsample) {
  check_ball(xyz, centers, radius, nsample);
  torch::NoGradGuard no_grad;
  const auto cloud = xyz.detach();
  const auto ctr = centers.detach().to(cloud.scalar_type());
  const int64_t n = cloud.size(1);
  // Differences as centre-minus-point broadcast (B, S, N, 3), like the loop.
  const auto d2 = squared_norm(cloud.unsqueeze(1) - ctr.unsqueeze(2));
  const auto r2 = torch::scalar_tensor(radius * radius, cloud.options());
  const auto inside = d2 < r2;
  const auto opts = torch::TensorOptions().dtype(torch::kLong).device(cloud.device());
  // Hits keep their index, misses become n; sorting puts the first hits first, in index order.
  auto key = torch::where(inside, torch::arange(n, opts).expand_as(d2), torch::full_like(d2, n, opts));
  if (nsample > n) {
    auto pad = torch::full({key.size(0), key.size(1), nsample - n}, n, opts);
    key = torch::cat({key, pad}, 2);
  }
  auto first = std::get<0>(torch::sort(key, 2)).narrow(2, 0, nsample);
  auto head = first.narrow(2, 0, 1);
  head = torch::where(head == n, torch::zeros_like(head), head);
  return torch::where(first == n, head.expand_as(first), first);
}

torch::Tensor gather_points(const torch::Tensor& values, const torch::Tensor& idx) {
  if (values.dim() != 3 || idx.dim() != 2 || idx.size(0) != values.size(0)) {
    throw InputError("gather_points: needs values (B, N, C) and idx (B, S)");
  }
  auto i = idx.to(torch::kLong).unsqueeze(-1).expand({idx.size(0), idx.size(1), values.size(2)});
  return torch::gather(values, 1, i);
}

torch::Tensor group_points(const torch::Tensor& values, const torch::Tensor& idx) {
  if (values.dim() != 3 || idx.dim() != 3 || idx.size(0) != values.size(0)) {
    throw InputError("group_points: needs values (B, N, C) and idx (B, S, k)");
  }
  const int64_t b = idx.size(0), s = idx.size(1), k = idx.size(2);
  return gather_points(values, idx.reshape({b, s * k})).reshape({b, s, k, values.size(2)});
}

}  // namespace bml::capture_torch
