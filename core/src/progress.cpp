#include "bml/core/progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>

namespace bml {
namespace {

std::string clock_text(double s) {
  if (!(s >= 0) || s > 1e7) return "--:--";
  const long t = static_cast<long>(s + 0.5);
  if (t >= 3600) return fmt::format("{}:{:02}:{:02}", t / 3600, (t / 60) % 60, t % 60);
  return fmt::format("{:02}:{:02}", t / 60, t % 60);
}

}  // namespace

Progress::Progress(std::string label, uint64_t total, std::string unit)
    : label_(std::move(label)), unit_(std::move(unit)), total_(total) {
  tty_ = isatty(fileno(stderr)) != 0;
  const char* env = std::getenv("BML_PROGRESS_INTERVAL");
  interval_s_ = env ? std::atof(env) : (tty_ ? 0.1 : 10.0);
  start_ = last_draw_ = std::chrono::steady_clock::now();
}

Progress::~Progress() {
  finish();
}

void Progress::advance(uint64_t n) {
  done_ += n;
  const auto now = std::chrono::steady_clock::now();
  std::unique_lock lock(mu_, std::try_to_lock);
  if (!lock.owns_lock() || finished_) return;
  if (std::chrono::duration<double>(now - last_draw_).count() < interval_s_) return;
  last_draw_ = now;
  draw(false);
}

void Progress::status(std::string text) {
  std::lock_guard lock(mu_);
  status_ = std::move(text);
}

void Progress::finish() {
  std::lock_guard lock(mu_);
  if (finished_) return;
  finished_ = true;
  draw(true);
}

void Progress::draw(bool final) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const uint64_t done = done_.load();
  const double rate = elapsed > 0 ? done / elapsed : 0.0;
  const double eta = (total_ > done && rate > 0) ? (total_ - done) / rate : 0.0;
  std::string counts =
      total_ ? fmt::format("{}/{} {}", done, total_, unit_) : fmt::format("{} {}", done, unit_);
  std::string tail = fmt::format("{:.1f} {}/s, {} elapsed{}", rate, unit_, clock_text(elapsed),
                                 final ? "" : ", ETA " + clock_text(eta));
  if (!status_.empty()) tail += ", " + status_;
  if (tty_) {
    std::string bar;
    if (total_) {
      const int width = 30;
      const int fill = static_cast<int>(width * std::min(1.0, double(done) / total_));
      bar = "[" + std::string(fill, '#') + std::string(width - fill, '.') + "] ";
    }
    std::fprintf(stderr, "\r\033[2K%s %s%s, %s%s", label_.c_str(), bar.c_str(), counts.c_str(), tail.c_str(),
                 final ? "\n" : "");
  } else {
    std::fprintf(stderr, "%s: %s%s, %s\n", label_.c_str(), counts.c_str(),
                 total_ ? fmt::format(" ({:.0f}%)", 100.0 * done / total_).c_str() : "", tail.c_str());
  }
  std::fflush(stderr);
}

}  // namespace bml
