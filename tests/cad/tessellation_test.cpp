#include "cad/tessellation.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace palletlab::cad {
namespace {

TEST(CircleSegments, IsSmallestMultipleOfTwelveMeetingTheSagitta) {
  for (const double radius_mm : {0.5, 4.0, 8.0, 12.0, 20.0, 40.0, 75.0}) {
    for (const double sagitta_mm : {0.01, 0.05, 0.2}) {
      const int n = CircleSegments(radius_mm, sagitta_mm);
      EXPECT_EQ(n % 12, 0) << "r=" << radius_mm << " s=" << sagitta_mm;
      EXPECT_GE(n, 24);
      EXPECT_LE(CircleSagitta(radius_mm, n), sagitta_mm) << "r=" << radius_mm << " n=" << n;
      if (n > 24) {
        EXPECT_GT(CircleSagitta(radius_mm, n - 12), sagitta_mm) << "r=" << radius_mm << " n=" << n;
      }
    }
  }
}

TEST(CircleSegments, DefaultSagittaValuesForCatalogueRadii) {
  // r(1 − cos(π/n)) ≤ 0.05: r = 40 needs n ≥ 62.8 → 72; r = 5 needs n ≥ 22.2 → 24.
  EXPECT_EQ(CircleSegments(40.0, 0.05), 72);
  EXPECT_EQ(CircleSegments(5.0, 0.05), 24);
  EXPECT_EQ(CircleSegments(20.0, 0.05), 48);
}

TEST(CircleSegments, RejectsNonPositiveInputs) {
  EXPECT_THROW(CircleSegments(0.0, 0.05), std::invalid_argument);
  EXPECT_THROW(CircleSegments(10.0, 0.0), std::invalid_argument);
  EXPECT_THROW(CircleSegments(-1.0, 0.05), std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::cad
