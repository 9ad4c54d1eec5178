#include "bml/capture/levels.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "bml/capture/resample.hpp"
#include "bml/capture/synthetic_motion.hpp"

namespace bml::capture {
namespace {

Trajectory window(int frames, uint64_t index) {
  SyntheticMotionOptions options;
  options.frames = frames;
  return synthetic_motion(options, 21, index);
}

TEST(Levels, DefaultScheduleGivesEightSixteenThirtyTwoTokens) {
  const LevelBuilder builder(LevelSchedule{});
  const std::vector<Trajectory> targets = builder.targets(window(32, 0));
  ASSERT_EQ(targets.size(), 3u);
  EXPECT_EQ(targets[0].rows(), 8);
  EXPECT_EQ(targets[1].rows(), 16);
  EXPECT_EQ(targets[2].rows(), 32);
  for (const Trajectory& t : targets) EXPECT_EQ(t.cols(), 24 * 9);
  EXPECT_EQ(builder.resample_to_next(0).rows(), 48);
  EXPECT_EQ(builder.resample_to_next(0).cols(), 24);
}

TEST(Levels, FineLevelIsTheFrameChainAndChannelsAreAnchorInOut) {
  const Trajectory w = window(16, 1);
  LevelSchedule schedule;
  schedule.frames = 16;
  const LevelBuilder builder(schedule);
  const std::vector<Trajectory> targets = builder.targets(w);
  ASSERT_EQ(targets.back().rows(), 16);
  const BezierChain fine = fit_natural_chain(w);
  for (int t = 0; t < 16; ++t) {
    for (int k = 0; k < 24; ++k) {
      const auto cell = targets.back().row(t).segment<9>(9 * k);
      EXPECT_EQ(cell.segment<3>(0), w.row(t).segment<3>(3 * k));
      EXPECT_EQ(cell.segment<3>(3), fine.in_handles.row(t).segment<3>(3 * k));
      EXPECT_EQ(cell.segment<3>(6), fine.out_handles.row(t).segment<3>(3 * k));
    }
  }
}

TEST(Levels, OffsetsRoundTripAndAreSmall) {
  LevelSchedule schedule;
  schedule.handles_as_offsets = true;
  const LevelBuilder builder(schedule);
  const Trajectory w = window(32, 2);
  const std::vector<BezierChain> chains = builder.chains(w);
  const std::vector<Trajectory> targets = builder.targets(w);
  for (int l = 0; l < builder.levels(); ++l) {
    const BezierChain back = unpack_level(builder.knots(l), targets[l], true);
    EXPECT_LT((back.in_handles - chains[l].in_handles).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((back.out_handles - chains[l].out_handles).cwiseAbs().maxCoeff(), 1e-15);
  }
  EXPECT_LT(targets[0].col(3).cwiseAbs().maxCoeff(), targets[0].col(0).cwiseAbs().maxCoeff() + 1);
}

TEST(Levels, AnyStrideSetAndWindowLength) {
  LevelSchedule schedule;
  schedule.frames = 30;
  schedule.strides = {8, 4, 2, 1};
  const LevelBuilder builder(schedule);
  const std::vector<BezierChain> chains = builder.chains(window(30, 3));
  ASSERT_EQ(chains.size(), 4u);
  EXPECT_EQ(chains[0].size(), 4);
  EXPECT_EQ(chains[3].size(), 30);
  // Nested P1 knots: resampling each level onto the next keeps its curve.
  for (int l = 0; l + 1 < builder.levels(); ++l) {
    const BezierChain up = resample(chains[l], builder.resample_to_next(l), builder.knots(l + 1));
    EXPECT_LT((sample_frames(up, 30) - sample_frames(chains[l], 30)).cwiseAbs().maxCoeff(), 1e-12);
  }
  EXPECT_THROW(builder.chains(window(32, 3)), std::invalid_argument);
  LevelSchedule bad;
  bad.strides = {2, 4, 1};
  EXPECT_THROW(LevelBuilder{bad}, std::invalid_argument);
}

TEST(Levels, EndHandleMaskDropsOnlyTheUnusedHandles) {
  const Trajectory mask = end_handle_mask(8, 2);
  EXPECT_EQ(mask.sum(), 8 * 18 - 2 * 2 * 3);
  EXPECT_EQ(mask.row(0).segment<3>(3).sum(), 0.0);
  EXPECT_EQ(mask.row(0).segment<3>(12).sum(), 0.0);
  EXPECT_EQ(mask.row(7).segment<3>(6).sum(), 0.0);
  EXPECT_EQ(mask.row(0).segment<3>(6).sum(), 3.0);
  EXPECT_EQ(mask.row(7).segment<3>(3).sum(), 3.0);
}

TEST(Levels, CoarserLevelsLoseMoreDetail) {
  const LevelBuilder builder(LevelSchedule{});
  double previous = -1.0;
  const Trajectory w = window(32, 4);
  const std::vector<BezierChain> chains = builder.chains(w);
  for (int l = builder.levels() - 1; l >= 0; --l) {
    const double err = (sample_frames(chains[l], 32) - w).norm();
    EXPECT_GT(err, previous);
    previous = err;
  }
}

// The representation ablation's fits: linear keyframes interpolate the anchors straight at every
// frame (the fine level included); the natural spline passes through the anchors and is not TAD.
TEST(Levels, LinearAndNaturalFitsSwapTheRepresentationOnTheSameAnchors) {
  const Trajectory w = window(16, 3);
  LevelSchedule schedule;
  schedule.frames = 16;
  const auto chains_with = [&](CoarseFit fit) {
    schedule.fit = fit;
    return LevelBuilder(schedule).chains(w);
  };
  const auto linear = chains_with(CoarseFit::kLinear);
  const auto natural = chains_with(CoarseFit::kNatural);
  const auto tad = chains_with(CoarseFit::kTad);
  ASSERT_EQ(linear.size(), 3u);
  const LevelBuilder builder(schedule);
  for (int l = 0; l < 3; ++l) {
    const auto& anchors = builder.anchor_frames(l);
    const Trajectory frames = sample_frames(linear[l], 16);
    for (size_t i = 0; i + 1 < anchors.size(); ++i)
      for (int f = anchors[i]; f <= anchors[i + 1]; ++f) {
        const double u = double(f - anchors[i]) / (anchors[i + 1] - anchors[i]);
        const Eigen::RowVectorXd lerp = (1 - u) * w.row(anchors[i]) + u * w.row(anchors[i + 1]);
        EXPECT_LT((frames.row(f) - lerp).cwiseAbs().maxCoeff(), 1e-9) << "level " << l << " frame " << f;
      }
    for (size_t i = 0; i < anchors.size(); ++i)
      EXPECT_LT((natural[l].anchors.row(i) - w.row(anchors[i])).cwiseAbs().maxCoeff(), 1e-12);
  }
  // The fine level of the splines is the frame chain; the coarse ones differ from TAD.
  EXPECT_LT((natural[2].in_handles - tad[2].in_handles).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT((natural[0].out_handles - tad[0].out_handles).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_GT((linear[2].out_handles - tad[2].out_handles).cwiseAbs().maxCoeff(), 1e-4);
}

// The DCT and B-spline fits: each coarse level passes through that representation's reconstruction
// with the level's budget at its anchors, tangent to it; a straight walk (in the B-spline's span)
// stays exact at every frame, a slow cosine (in the DCT's) at the anchors; the fine level is the
// frame chain, and the coarse levels are neither TAD's nor each other's.
TEST(Levels, DctAndBsplineFitsCarryTheirReconstructionInTheLevelChains) {
  const Trajectory w = window(16, 5);
  LevelSchedule schedule;
  schedule.frames = 16;
  const auto chains_with = [&](CoarseFit fit, const Trajectory& x) {
    schedule.fit = fit;
    return LevelBuilder(schedule).chains(x);
  };
  schedule.fit = CoarseFit::kTad;
  const LevelBuilder builder(schedule);
  const auto tad = chains_with(CoarseFit::kTad, w);
  std::vector<std::vector<BezierChain>> fits;
  for (const auto& [fit, name] : {std::pair{CoarseFit::kDct, "dct"}, std::pair{CoarseFit::kBspline, "bspline"}}) {
    const auto chains = chains_with(fit, w);
    ASSERT_EQ(chains.size(), 3u);
    const auto rep = make_representation(name);
    for (int l = 0; l < 2; ++l) {
      const auto& anchors = builder.anchor_frames(l);
      const Trajectory r = rep->reconstruct(w, static_cast<int>(anchors.size()));
      const BezierChain through = fit_natural_chain(r);
      for (size_t i = 0; i < anchors.size(); ++i) {
        EXPECT_LT((chains[l].anchors.row(i) - r.row(anchors[i])).cwiseAbs().maxCoeff(), 1e-12) << name;
        EXPECT_LT((evaluate(chains[l], anchors[i], Derivative::kVelocity) -
                   evaluate(through, anchors[i], Derivative::kVelocity))
                      .cwiseAbs()
                      .maxCoeff(),
                  1e-9)
            << name << " level " << l << " anchor " << i;
      }
      EXPECT_GT((chains[l].out_handles - tad[l].out_handles).cwiseAbs().maxCoeff(), 1e-4) << name;
    }
    EXPECT_LT((chains[2].in_handles - tad[2].in_handles).cwiseAbs().maxCoeff(), 1e-12) << name;
    fits.push_back(chains);
  }
  EXPECT_GT((fits[0][0].anchors - fits[1][0].anchors).cwiseAbs().maxCoeff(), 1e-4);

  Trajectory walk(16, w.cols());
  for (int f = 0; f < 16; ++f)
    for (int c = 0; c < w.cols(); ++c) walk(f, c) = 0.1 * c + 0.02 * (c % 3 + 1) * f;
  for (const BezierChain& chain : chains_with(CoarseFit::kBspline, walk))
    EXPECT_LT((sample_frames(chain, 16) - walk).cwiseAbs().maxCoeff(), 1e-6);
  Trajectory slow(16, w.cols());
  for (int f = 0; f < 16; ++f)
    for (int c = 0; c < w.cols(); ++c) slow(f, c) = 0.1 * c + 0.3 * std::cos(M_PI * (f + 0.5) / 16);
  const auto dct = chains_with(CoarseFit::kDct, slow);
  for (int l = 0; l < 3; ++l) {
    const auto& anchors = builder.anchor_frames(l);
    for (size_t i = 0; i < anchors.size(); ++i)
      EXPECT_LT((dct[l].anchors.row(i) - slow.row(anchors[i])).cwiseAbs().maxCoeff(), 1e-9) << l;
  }
}

}  // namespace
}  // namespace bml::capture
