#include "bml/capture/representation.hpp"

#include <gtest/gtest.h>

#include "bml/capture/synthetic_motion.hpp"

namespace bml::capture {
namespace {

Trajectory window(int frames, uint64_t index) {
  SyntheticMotionOptions options;
  options.frames = frames;
  options.joints = 8;
  return synthetic_motion(options, 31, index);
}

double rms(const Trajectory& a, const Trajectory& b) {
  return std::sqrt((a - b).squaredNorm() / a.size());
}

TEST(Representation, FactoryKnowsEveryNameAndRejectsOthers) {
  for (const std::string& name : representation_names()) {
    EXPECT_EQ(make_representation(name)->name(), name);
  }
  EXPECT_THROW(make_representation("vae"), std::invalid_argument);
}

TEST(Representation, FullBudgetIsExactAndShapesMatch) {
  const Trajectory w = window(32, 0);
  for (const std::string& name : representation_names()) {
    const auto rep = make_representation(name);
    const Coded coded = rep->encode(w, 32);
    EXPECT_EQ(coded.params.rows(), 32) << name;
    EXPECT_EQ(coded.params.cols(), 3 * rep->channels() * 8) << name;
    EXPECT_LT(rms(rep->decode(coded), w), 1e-10) << name;
  }
}

TEST(Representation, ErrorShrinksWithMoreUnits) {
  const Trajectory w = window(32, 1);
  for (const std::string& name : representation_names()) {
    const auto rep = make_representation(name);
    double previous = 1e9;
    for (int units : {4, 8, 16}) {
      const double err = rms(rep->reconstruct(w, units), w);
      EXPECT_LT(err, previous) << name << " at " << units;
      previous = err;
    }
  }
}

TEST(Representation, BudgetsAndUnitClamping) {
  const auto bezier = make_representation("bezier_tad");
  EXPECT_EQ(bezier->stored_points(32, 8), 22);
  EXPECT_EQ(bezier->units_for(32, 1), 2);
  const auto bspline = make_representation("bspline");
  EXPECT_EQ(bspline->units_for(32, 2), 4);
  EXPECT_EQ(bspline->units_for(32, 46), 32);
  EXPECT_EQ(make_representation("dct")->units_for(32, 46), 32);
}

TEST(Representation, DctAndBsplineReproduceWhatTheyCanRepresent) {
  // A cubic in time is in the B-spline space for any n_c >= 4; the DCT keeps a constant exactly.
  Trajectory cubic(32, 3), constant(32, 3);
  for (int t = 0; t < 32; ++t) {
    const double x = t / 31.0;
    cubic.row(t) << x * x * x - x, 0.5 * x * x, 1.0 - x;
    constant.row(t) << 0.1, 0.2, 0.3;
  }
  EXPECT_LT(rms(make_representation("bspline")->reconstruct(cubic, 5), cubic), 1e-12);
  EXPECT_LT(rms(make_representation("dct")->reconstruct(constant, 1), constant), 1e-14);
  // Linear keyframes hit the keyframes exactly.
  const Trajectory w = window(32, 2);
  const auto linear = make_representation("linear");
  const Coded coded = linear->encode(w, 8);
  const Trajectory rec = linear->decode(coded);
  for (int i = 0; i < coded.knots.size(); ++i) {
    EXPECT_EQ(rec.row(static_cast<int>(coded.knots[i])), w.row(static_cast<int>(coded.knots[i])));
  }
}

TEST(Representation, TadBeatsTheOthersPerAnchorOnSmoothMotion) {
  double tad = 0.0, natural = 0.0, linear = 0.0;
  for (uint64_t i = 0; i < 8; ++i) {
    const Trajectory w = window(32, 10 + i);
    tad += rms(make_representation("bezier_tad")->reconstruct(w, 8), w);
    natural += rms(make_representation("bezier_natural")->reconstruct(w, 8), w);
    linear += rms(make_representation("linear")->reconstruct(w, 8), w);
  }
  EXPECT_LT(tad, natural);
  EXPECT_LT(tad, linear);
}

}  // namespace
}  // namespace bml::capture
