#include "bml/capture/compression_study.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "bml/capture/synthetic_motion.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace bml::capture {
namespace {

std::vector<MotionClip> clips(int count, int frames) {
  std::vector<MotionClip> out;
  SyntheticMotionOptions options;
  options.frames = frames;
  for (int i = 0; i < count; ++i) {
    out.push_back({"synthetic_" + std::to_string(i), 30.0, synthetic_motion(options, 5, i)});
  }
  return out;
}

TEST(CompressionStudy, OneRowPerFractionBudgetAndRepresentation) {
  const std::vector<StudyRow> rows = run_compression_study(clips(2, 100));
  ASSERT_EQ(rows.size(), 4u * 2u * 4u);
  for (const StudyRow& r : rows) {
    EXPECT_EQ(r.windows, 6);  // 3 full windows of 32 in each 100-frame clip
    EXPECT_GE(r.jpe_mm, 0.0);
    EXPECT_TRUE(std::isfinite(r.accel_mm_frame2));
  }
  // More retained units never hurt; the parameter budget helps the competitors.
  auto find = [&](const std::string& rep, double r, Budget b) {
    for (const StudyRow& row : rows) {
      if (row.representation == rep && row.fraction == r && row.budget == b) return row;
    }
    ADD_FAILURE() << rep;
    return StudyRow{};
  };
  for (const char* rep : {"bezier_tad", "linear", "dct", "bspline"}) {
    EXPECT_LT(find(rep, 0.5, Budget::kAnchors).jpe_mm, find(rep, 0.125, Budget::kAnchors).jpe_mm);
  }
  EXPECT_LT(find("dct", 0.25, Budget::kParameters).jpe_mm, find("dct", 0.25, Budget::kAnchors).jpe_mm);
  EXPECT_EQ(find("dct", 0.25, Budget::kParameters).units, 22);
  EXPECT_EQ(find("bezier_tad", 0.25, Budget::kParameters).stored_points, 22);
  EXPECT_EQ(find("bspline", 0.0625, Budget::kAnchors).stored_points, 4);
}

TEST(CompressionStudy, IsDeterministicAndSkipsShortClips) {
  const auto a = run_compression_study(clips(1, 64));
  const auto b = run_compression_study(clips(1, 64));
  EXPECT_EQ(study_csv(a), study_csv(b));
  StudyOptions options;
  options.window = 16;
  const auto rows = run_compression_study(clips(1, 20), options);
  EXPECT_EQ(rows.front().windows, 1);
  EXPECT_EQ(run_compression_study(clips(1, 10)).front().windows, 0);
}

TEST(CompressionStudy, RetimeKeepsTheCurve) {
  const MotionClip clip = clips(1, 61).front();
  const MotionClip half = retime(clip, 15.0);
  ASSERT_EQ(half.joints.rows(), 31);
  for (int t = 0; t < 31; ++t) EXPECT_LT((half.joints.row(t) - clip.joints.row(2 * t)).norm(), 1e-12);
  EXPECT_EQ(retime(clip, 60.0).joints.rows(), 121);
}

TEST(CompressionStudy, WritesCsvMarkdownAndPng) {
  const auto rows = run_compression_study(clips(1, 64));
  const std::string csv = study_csv(rows);
  EXPECT_EQ(csv.rfind("representation,fraction,budget,", 0), 0u);
  const std::string md = study_markdown(rows);
  EXPECT_NE(md.find("| 1/16 | parameters |"), std::string::npos);
  const std::filesystem::path dir = test::scratch_dir();
  write_study(rows, dir / "study");
  for (const char* ext : {".csv", ".md", ".png"}) {
    EXPECT_GT(std::filesystem::file_size(dir / (std::string("study") + ext)), 100u) << ext;
  }
}

}  // namespace
}  // namespace bml::capture
