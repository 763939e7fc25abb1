#include "engine/studies/boundary_angle.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace armscye {
namespace {

// An angle with `st` stretched and `un` unstretched successes of n trials (successes first).
AngleTrials angle(double psi, int st, int un, int n = 10) {
  AngleTrials a{psi, std::vector<bool>(n, false), std::vector<bool>(n, false)};
  for (int i = 0; i < st; ++i)
    a.stretched[i] = true;
  for (int i = 0; i < un; ++i)
    a.unstretched[i] = true;
  return a;
}

TEST(BoundaryAngle, IsWhereTheStaticArmCatchesUp) {
  // the stretch rescues 60 and 70; from 80 up the static arm does as well
  const std::vector<AngleTrials> a = {angle(60, 6, 0), angle(70, 8, 3), angle(80, 9, 9),
                                      angle(90, 10, 10), angle(100, 9, 10)};
  const BoundaryAngle b = boundaryAngle(a);
  ASSERT_TRUE(b.psi_deg.has_value());
  EXPECT_EQ(*b.psi_deg, 80.0);
  EXPECT_FALSE(b.at_range_start);
  EXPECT_EQ(boundaryAngleIndex(a), std::optional<std::size_t>(2));
  EXPECT_LE(b.low_deg, 80.0);
  EXPECT_GE(b.high_deg, 80.0);
  EXPECT_GT(b.share_reached, 0.5);
}

TEST(BoundaryAngle, EachAngleStandsOnItsOwn) {
  // the static arm's wins at 80-100 do not hide its loss at 60 (a pooled tail would say <= 60)
  const std::vector<AngleTrials> a = {angle(60, 6, 0), angle(80, 1, 10), angle(100, 9, 10)};
  EXPECT_EQ(boundaryAngle(a).psi_deg, std::optional<double>(80.0));
  // one unlucky trial at 90 moves psi* above it
  const std::vector<AngleTrials> b = {angle(70, 8, 2), angle(80, 9, 9), angle(90, 10, 9),
                                      angle(100, 9, 10)};
  EXPECT_EQ(boundaryAngle(b).psi_deg, std::optional<double>(100.0));
}

TEST(BoundaryAngle, NotReachedWhenTheLargestAngleFails) {
  const std::vector<AngleTrials> a = {angle(60, 6, 0), angle(170, 10, 8)};
  const BoundaryAngle b = boundaryAngle(a);
  EXPECT_FALSE(b.psi_deg.has_value());
  EXPECT_FALSE(boundaryAngleIndex(a).has_value());
}

TEST(BoundaryAngle, AtTheRangeStartWhenTheStretchNeverHelps) {
  const BoundaryAngle b = boundaryAngle({angle(60, 3, 3), angle(90, 5, 7)});
  EXPECT_EQ(b.psi_deg, std::optional<double>(60.0));
  EXPECT_TRUE(b.at_range_start);
}

TEST(BoundaryAngle, SameDataSameInterval) {
  const std::vector<AngleTrials> a = {angle(60, 6, 1), angle(80, 8, 6), angle(100, 9, 9)};
  const BoundaryAngle x = boundaryAngle(a), y = boundaryAngle(a);
  EXPECT_EQ(x.low_deg, y.low_deg);
  EXPECT_EQ(x.high_deg, y.high_deg);
  EXPECT_EQ(x.share_reached, y.share_reached);
}

TEST(BoundaryAngle, NoIntervalWhenMostResamplesDoNotReachIt) {
  // a clear loss at the top: nearly every resample keeps it
  const BoundaryAngle b = boundaryAngle({angle(60, 5, 5), angle(150, 10, 2)});
  EXPECT_LT(b.share_reached, 0.5);
  EXPECT_TRUE(std::isnan(b.low_deg));
}

TEST(BoundaryAngle, BadInputIsRefused) {
  EXPECT_THROW(boundaryAngle({angle(90, 1, 1), angle(80, 1, 1)}), std::invalid_argument);
  AngleTrials uneven = angle(90, 1, 1);
  uneven.unstretched.pop_back();
  EXPECT_THROW(boundaryAngle({uneven}), std::invalid_argument);
  EXPECT_THROW(boundaryAngle({angle(90, 0, 0, 0)}), std::invalid_argument);
  EXPECT_THROW(boundaryAngle({angle(90, 1, 1)}, {.resamples = 0}), std::invalid_argument);
}

}  // namespace
}  // namespace armscye
