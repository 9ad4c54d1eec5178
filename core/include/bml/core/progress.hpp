#pragma once
// Progress reporting for long work: a redrawn bar with rate and ETA on a TTY,
// periodic plain lines otherwise (CI logs). Thread-safe; output goes to stderr.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace bml {

class Progress {
 public:
  // total = 0 means unknown; unit names what is counted ("frames", "rays").
  Progress(std::string label, uint64_t total, std::string unit = "items");
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void advance(uint64_t n = 1);
  // A short status shown after the bar (e.g. "loss 0.123").
  void status(std::string text);
  // Prints the final line; called by the destructor if not called before.
  void finish();

  uint64_t done() const { return done_.load(); }

 private:
  void draw(bool final);

  std::string label_;
  std::string unit_;
  uint64_t total_;
  std::atomic<uint64_t> done_{0};
  std::string status_;
  bool tty_;
  bool finished_ = false;
  double interval_s_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::mutex mu_;
};

}  // namespace bml
