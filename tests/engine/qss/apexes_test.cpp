// Corner apexes of a periodic speed profile (engine/qss/apexes.hpp): the minima that rise by the
// prominence on both sides, and which sample of a flat minimum is the apex.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/qss/apexes.hpp"

namespace pitwall::engine::qss {
namespace {

using Indices = std::vector<std::size_t>;

TEST(FindApexes, TwoCornersOfALap) {
  // Two corners (60 and 40 m/s) between 90 m/s straights, 100 samples.
  std::vector<double> v(100);
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double x = static_cast<double>(i);
    v[i] = 90.0 - 30.0 * std::exp(-std::pow((x - 25.0) / 5.0, 2)) -
           50.0 * std::exp(-std::pow((x - 75.0) / 5.0, 2));
  }
  EXPECT_EQ(find_apexes(v, 2.0), (Indices{25, 75}));
  EXPECT_EQ(find_apexes(v, 2.0, FlatApex::kLast), (Indices{25, 75}));
}

TEST(FindApexes, RipplesBelowTheProminenceAreNoCorners) {
  // A corner (60 m/s), then a dip of 0.5 m/s on the straight.
  const std::vector<double> v{70, 60, 70, 80, 81, 80.5, 81, 82, 80};
  EXPECT_EQ(find_apexes(v, 2.0), (Indices{1}));
  EXPECT_EQ(find_apexes(v, 0.5), (Indices{1, 5}));
}

TEST(FindApexes, FlatMinimumFirstOrLastSample) {
  // An arc driven at constant speed: samples 3..5 are the flat bottom.
  const std::vector<double> v{90, 80, 70, 50, 50, 50, 70, 80, 90, 95};
  EXPECT_EQ(find_apexes(v, 2.0, FlatApex::kFirst), (Indices{3}));
  EXPECT_EQ(find_apexes(v, 2.0, FlatApex::kLast), (Indices{5}));
}

TEST(FindApexes, FlatMinimumAcrossTheStartStaysInOrder) {
  // The flat bottom runs from sample 8 over the start to sample 1; a second corner at 5.
  const std::vector<double> v{50, 50, 70, 90, 70, 60, 80, 90, 50, 50};
  EXPECT_EQ(find_apexes(v, 2.0, FlatApex::kFirst), (Indices{5, 8}));
  EXPECT_EQ(find_apexes(v, 2.0, FlatApex::kLast), (Indices{1, 5}));
}

TEST(FindApexes, ConstantProfileHasOneApex) {
  EXPECT_EQ(find_apexes(std::vector<double>(7, 42.0), 2.0), (Indices{0}));
  EXPECT_TRUE(find_apexes({}, 2.0).empty());
}

}  // namespace
}  // namespace pitwall::engine::qss
