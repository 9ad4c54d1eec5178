#pragma once
// Scoring external predictions: SMPL-convention .npz files with joints [T, 24, 3].
#include <bml/eval/metrics.hpp>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace bml::eval {

// joints [T, 24, 3] of an SMPL-convention npz as T x 72; InputError naming the file otherwise.
JointSequence load_npz_joints(const std::filesystem::path& file);

// Scores pred against gt (equal frame counts required).
MetricReport evaluate_npz(const std::filesystem::path& pred, const std::filesystem::path& gt,
                          const MetricOptions& options);

// Predictions of `bmlicap infer` (one <sequence>.npz per sequence in pred_dir) against a
// dataset's ground truth (motion.npz joints, sensor frame), over the sequences of a split.
struct DatasetEvaluation {
  MetricReport all;        // every frame of every sequence, concatenated
  MetricReport mean_pose;  // baseline: the mean training pose at the GT pelvis
  std::vector<std::pair<std::string, double>> per_sequence_mpjpe_mm;
  std::vector<std::pair<double, double>> occlusion_mpjpe_mm;  // (bin upper edge, MPJPE), bins of 0.1
  long frames = 0;
};
// The mean pose comes from the train split of `mean_pose_data` (default: data_dir itself).
DatasetEvaluation evaluate_dataset(const std::filesystem::path& pred_dir,
                                   const std::filesystem::path& data_dir, const std::string& split,
                                   const MetricOptions& options,
                                   const std::filesystem::path& mean_pose_data = {});
std::string dataset_evaluation_json(const DatasetEvaluation& e, const MetricOptions& options);
std::string dataset_evaluation_text(const DatasetEvaluation& e, const MetricOptions& options);

// Every metric and every switch as one JSON document.
std::string metrics_json(const MetricReport& report, const MetricOptions& options);
// A short human-readable summary, one metric per line.
std::string metrics_text(const MetricReport& report, const MetricOptions& options);

}  // namespace bml::eval
