#pragma once
// The compression study (method doc §13): for retained fractions r and each representation,
// code non-overlapping windows of world-frame joint positions with M = ceil(r T) units and
// report the mean joint error and acceleration error of all reconstructed frames, under the
// same-anchors and the same-stored-parameters budgets.
#include <filesystem>
#include <string>
#include <vector>

#include "bml/capture/trajectory.hpp"

namespace bml::capture {

// One motion: T x 3K world-frame joint positions (metres) at `fps`.
struct MotionClip {
  std::string name;
  double fps = 30.0;
  Trajectory joints;
};

// Anchors: every representation gets M units. Parameters: Bézier keeps M anchors (3M - 2
// stored points per joint), the others get 3M - 2 units.
enum class Budget { kAnchors, kParameters };
const char* budget_name(Budget budget);

struct StudyOptions {
  int window = 32;
  std::vector<double> fractions = {0.5, 0.25, 0.125, 0.0625};
  std::vector<std::string> representations = {"bezier_tad", "linear", "dct", "bspline"};
};

struct StudyRow {
  std::string representation;
  double fraction = 0.0;
  Budget budget = Budget::kAnchors;
  int anchors = 0;        // M = ceil(r T)
  int units = 0;          // units the representation used
  int stored_points = 0;  // 3-D points stored per joint (may exceed the budget: B-spline >= 4)
  long windows = 0;
  double jpe_mm = 0.0;           // mean per-joint position error over all frames
  double accel_mm_frame2 = 0.0;  // mean per-joint error of the second difference
};

// The rows for all (fraction, budget, representation); clips shorter than a window are skipped.
std::vector<StudyRow> run_compression_study(const std::vector<MotionClip>& clips,
                                            const StudyOptions& options = {});

// The clip resampled to `fps` through its natural fine chain.
MotionClip retime(const MotionClip& clip, double fps);

// CSV with a header line, and a markdown table (JPE / accel per representation and budget).
std::string study_csv(const std::vector<StudyRow>& rows);
std::string study_markdown(const std::vector<StudyRow>& rows);

// Writes <stem>.csv, <stem>.md and <stem>.png (JPE against r, log-log, one line per
// representation and budget), each atomically.
void write_study(const std::vector<StudyRow>& rows, const std::filesystem::path& stem);

}  // namespace bml::capture
