#pragma once
// Scoring external predictions: SMPL-convention .npz files with joints [T, 24, 3].
#include <bml/eval/metrics.hpp>
#include <filesystem>
#include <string>

namespace bml::eval {

// joints [T, 24, 3] of an SMPL-convention npz as T x 72; InputError naming the file otherwise.
JointSequence load_npz_joints(const std::filesystem::path& file);

// Scores pred against gt (equal frame counts required).
MetricReport evaluate_npz(const std::filesystem::path& pred, const std::filesystem::path& gt,
                          const MetricOptions& options);

// Every metric and every switch as one JSON document.
std::string metrics_json(const MetricReport& report, const MetricOptions& options);
// A short human-readable summary, one metric per line.
std::string metrics_text(const MetricReport& report, const MetricOptions& options);

}  // namespace bml::eval
