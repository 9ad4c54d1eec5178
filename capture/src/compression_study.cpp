#include "bml/capture/compression_study.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>

#include "bml/capture/bezier_chain.hpp"
#include "bml/capture/representation.hpp"
#include "bml/core/files.hpp"
#include "bml/core/plot.hpp"

namespace bml::capture {

const char* budget_name(Budget budget) {
  return budget == Budget::kAnchors ? "anchors" : "parameters";
}

namespace {

// Sums of per-joint errors over all frames and interior frames.
struct ErrorSum {
  double position = 0.0;
  double accel = 0.0;
  long positions = 0;
  long accels = 0;
  long windows = 0;
};

void accumulate(const Trajectory& truth, const Trajectory& rec, ErrorSum& sum) {
  const int frames = static_cast<int>(truth.rows());
  const int joints = joint_count(truth);
  for (int t = 0; t < frames; ++t) {
    for (int k = 0; k < joints; ++k) {
      sum.position += (rec.row(t).segment<3>(3 * k) - truth.row(t).segment<3>(3 * k)).norm();
    }
  }
  sum.positions += static_cast<long>(frames) * joints;
  for (int t = 1; t + 1 < frames; ++t) {
    for (int k = 0; k < joints; ++k) {
      const auto a_rec = rec.row(t - 1).segment<3>(3 * k) - 2.0 * rec.row(t).segment<3>(3 * k) +
                         rec.row(t + 1).segment<3>(3 * k);
      const auto a_true = truth.row(t - 1).segment<3>(3 * k) - 2.0 * truth.row(t).segment<3>(3 * k) +
                          truth.row(t + 1).segment<3>(3 * k);
      sum.accel += (a_rec - a_true).norm();
    }
  }
  sum.accels += static_cast<long>(std::max(0, frames - 2)) * joints;
  ++sum.windows;
}

std::string fraction_label(double fraction) {
  const double inverse = 1.0 / fraction;
  if (std::abs(inverse - std::round(inverse)) < 1e-9) {
    return fmt::format("1/{}", static_cast<int>(std::round(inverse)));
  }
  return fmt::format("{:g}", fraction);
}

}  // namespace

std::vector<StudyRow> run_compression_study(const std::vector<MotionClip>& clips,
                                            const StudyOptions& options) {
  const int window = options.window;
  if (window < 2) throw std::invalid_argument("compression study: window must be >= 2 frames");
  std::vector<std::unique_ptr<Representation>> reps;
  for (const std::string& name : options.representations) reps.push_back(make_representation(name));

  std::vector<StudyRow> rows;
  for (double fraction : options.fractions) {
    if (!(fraction > 0.0 && fraction <= 1.0)) {
      throw std::invalid_argument(fmt::format("compression study: fraction {} not in (0, 1]", fraction));
    }
    const int m = static_cast<int>(std::ceil(fraction * window - 1e-9));
    for (Budget budget : {Budget::kAnchors, Budget::kParameters}) {
      for (const auto& rep : reps) {
        const bool bezier = rep->channels() == 3;
        const int requested = budget == Budget::kAnchors || bezier ? m : 3 * m - 2;
        ErrorSum sum;
        // Non-overlapping windows of every clip.
        for (const MotionClip& clip : clips) {
          for (Eigen::Index start = 0; start + window <= clip.joints.rows(); start += window) {
            const Trajectory truth = clip.joints.middleRows(start, window);
            accumulate(truth, rep->reconstruct(truth, requested), sum);
          }
        }
        StudyRow row;
        row.representation = rep->name();
        row.fraction = fraction;
        row.budget = budget;
        row.anchors = m;
        row.units = rep->units_for(window, requested);
        row.stored_points = rep->stored_points(window, requested);
        row.windows = sum.windows;
        row.jpe_mm = sum.positions ? 1000.0 * sum.position / sum.positions : 0.0;
        row.accel_mm_frame2 = sum.accels ? 1000.0 * sum.accel / sum.accels : 0.0;
        rows.push_back(row);
      }
    }
  }
  return rows;
}

MotionClip retime(const MotionClip& clip, double fps) {
  if (!(fps > 0.0)) throw std::invalid_argument(fmt::format("retime: fps {} must be > 0", fps));
  const BezierChain fine = fit_natural_chain(clip.joints);
  const double duration = (clip.joints.rows() - 1) / clip.fps;
  const int frames = static_cast<int>(std::floor(duration * fps + 1e-9)) + 1;
  Eigen::VectorXd taus(frames);
  for (int t = 0; t < frames; ++t) taus[t] = t * clip.fps / fps;
  return {clip.name, fps, evaluate(fine, taus)};
}

std::string study_csv(const std::vector<StudyRow>& rows) {
  std::string out =
      "representation,fraction,budget,anchors,units,stored_points,windows,jpe_mm,accel_mm_frame2\n";
  for (const StudyRow& r : rows) {
    out += fmt::format("{},{:g},{},{},{},{},{},{:.4f},{:.4f}\n", r.representation, r.fraction,
                       budget_name(r.budget), r.anchors, r.units, r.stored_points, r.windows, r.jpe_mm,
                       r.accel_mm_frame2);
  }
  return out;
}

std::string study_markdown(const std::vector<StudyRow>& rows) {
  // Column order: representations as first seen; one line per (fraction, budget).
  std::vector<std::string> reps;
  std::vector<std::pair<double, Budget>> lines;
  std::map<std::pair<std::pair<double, int>, std::string>, const StudyRow*> cell;
  for (const StudyRow& r : rows) {
    if (std::find(reps.begin(), reps.end(), r.representation) == reps.end()) {
      reps.push_back(r.representation);
    }
    const std::pair<double, Budget> line{r.fraction, r.budget};
    if (std::find(lines.begin(), lines.end(), line) == lines.end()) lines.push_back(line);
    cell[{{r.fraction, static_cast<int>(r.budget)}, r.representation}] = &r;
  }
  std::string out = "| r | budget | M |";
  std::string rule = "|---|---|---|";
  for (const std::string& rep : reps) {
    out += " " + rep + " |";
    rule += "---|";
  }
  out += "\n" + rule + "\n";
  for (const auto& [fraction, budget] : lines) {
    const StudyRow* any = nullptr;
    std::string cells;
    for (const std::string& rep : reps) {
      auto it = cell.find({{fraction, static_cast<int>(budget)}, rep});
      if (it == cell.end()) {
        cells += " — |";
        continue;
      }
      const StudyRow& r = *it->second;
      any = &r;
      const bool over = budget == Budget::kParameters && r.stored_points > 3 * r.anchors - 2 && r.anchors > 1;
      const bool over_anchors = budget == Budget::kAnchors && r.units > r.anchors;
      cells += fmt::format(" {:.2f} / {:.2f} ({} pts){} |", r.jpe_mm, r.accel_mm_frame2, r.stored_points,
                           over || over_anchors ? "*" : "");
    }
    out += fmt::format("| {} | {} | {} |{}\n", fraction_label(fraction), budget_name(budget),
                       any ? any->anchors : 0, cells);
  }
  out +=
      "\nCells: mean JPE mm / mean accel error mm/frame² (stored 3-D points per joint). "
      "* = over budget (the B-spline needs at least 4 control points).\n";
  return out;
}

void write_study(const std::vector<StudyRow>& rows, const std::filesystem::path& stem) {
  std::filesystem::path base = stem;
  write_file_atomic(base.replace_extension(".csv"), study_csv(rows));
  write_file_atomic(base.replace_extension(".md"), study_markdown(rows));
  // One series per (representation, budget); Bézier is the same under both budgets.
  LinePlot plot;
  plot.title = "Compression study: mean joint error";
  plot.x_label = "retained fraction r";
  plot.y_label = "JPE (mm)";
  plot.log_x = true;
  plot.log_y = true;
  std::map<std::string, size_t> index;
  for (const StudyRow& r : rows) {
    const bool bezier = r.representation.rfind("bezier", 0) == 0;
    if (bezier && r.budget == Budget::kParameters) continue;
    const std::string name =
        bezier ? r.representation : r.representation + " (" + budget_name(r.budget) + ")";
    auto [it, added] = index.emplace(name, plot.series.size());
    if (added) plot.series.push_back({name, {}, {}});
    plot.series[it->second].x.push_back(r.fraction);
    plot.series[it->second].y.push_back(std::max(r.jpe_mm, 1e-3));
  }
  write_line_plot(base.replace_extension(".png"), plot);
}

}  // namespace bml::capture
