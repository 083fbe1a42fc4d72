#include "recog/linear_assignment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>

namespace palletlab::recog {
namespace {

double TotalWeight(const Eigen::MatrixXd& weight, const std::vector<int>& column_of_row) {
  double total = 0.0;
  for (size_t r = 0; r < column_of_row.size(); ++r) {
    if (column_of_row[r] >= 0) total += weight(static_cast<Eigen::Index>(r), column_of_row[r]);
  }
  return total;
}

// The best total by trying every injection of the smaller side into the larger one.
double BruteForceBest(const Eigen::MatrixXd& weight) {
  const bool transpose = weight.rows() > weight.cols();
  const Eigen::MatrixXd w = transpose ? Eigen::MatrixXd(weight.transpose()) : weight;
  std::vector<int> columns(static_cast<size_t>(w.cols()));
  std::iota(columns.begin(), columns.end(), 0);
  double best = 0.0;
  do {
    double total = 0.0;
    for (Eigen::Index r = 0; r < w.rows(); ++r) total += w(r, columns[static_cast<size_t>(r)]);
    best = std::max(best, total);
  } while (std::next_permutation(columns.begin(), columns.end()));
  return best;
}

TEST(MaxWeightAssignment, MatchesBruteForceOnRandomMatrices) {
  std::mt19937 random(3);
  std::uniform_int_distribution<int> size(1, 6);
  std::uniform_real_distribution<double> value(0.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    Eigen::MatrixXd weight(size(random), size(random));
    for (Eigen::Index i = 0; i < weight.size(); ++i) {
      // A third of the entries 0 (no candidate pair), as in line stereo.
      weight(i) = value(random) < 0.33 ? 0.0 : value(random);
    }
    const std::vector<int> column_of_row = MaxWeightAssignment(weight);
    ASSERT_EQ(column_of_row.size(), static_cast<size_t>(weight.rows()));
    // One-to-one, and only pairs of positive weight.
    std::vector<bool> taken(static_cast<size_t>(weight.cols()), false);
    for (size_t r = 0; r < column_of_row.size(); ++r) {
      const int c = column_of_row[r];
      if (c < 0) continue;
      ASSERT_LT(c, weight.cols());
      EXPECT_FALSE(taken[static_cast<size_t>(c)]) << "trial " << trial;
      taken[static_cast<size_t>(c)] = true;
      EXPECT_GT(weight(static_cast<Eigen::Index>(r), c), 0.0) << "trial " << trial;
    }
    EXPECT_NEAR(TotalWeight(weight, column_of_row), BruteForceBest(weight), 1e-12)
        << "trial " << trial << "\n"
        << weight;
  }
}

// The mutual-best rule keeps only (0, 0) here (0.9 is both segments' best); the assignment
// prefers 0.8 + 0.8.
TEST(MaxWeightAssignment, PrefersTheLargerTotalToTheLargestEntry) {
  Eigen::MatrixXd weight(2, 2);
  weight << 0.9, 0.8, 0.8, 0.0;
  EXPECT_EQ(MaxWeightAssignment(weight), (std::vector<int>{1, 0}));
}

TEST(MaxWeightAssignment, EmptyAndZeroMatrices) {
  EXPECT_TRUE(MaxWeightAssignment(Eigen::MatrixXd(0, 3)).empty());
  EXPECT_EQ(MaxWeightAssignment(Eigen::MatrixXd::Zero(2, 0)), (std::vector<int>{-1, -1}));
  EXPECT_EQ(MaxWeightAssignment(Eigen::MatrixXd::Zero(2, 2)), (std::vector<int>{-1, -1}));
}

TEST(MaxWeightAssignment, RejectsNegativeAndNonFiniteWeights) {
  Eigen::MatrixXd weight = Eigen::MatrixXd::Ones(2, 2);
  weight(1, 0) = -0.5;
  EXPECT_THROW(MaxWeightAssignment(weight), std::invalid_argument);
  weight(1, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(MaxWeightAssignment(weight), std::invalid_argument);
  weight(1, 0) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(MaxWeightAssignment(weight), std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::recog
