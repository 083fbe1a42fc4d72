// The linear assignment problem: the one-to-one pairing of rows and columns of a weight matrix
// with the largest total weight. Line stereo uses it for uniqueness (each left segment pairs with
// at most one right segment and vice versa, LineStereoOptions::Uniqueness::kAssignment), where
// keeping only mutual best partners (thesis §4.4) loses repeated structure.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace palletlab::recog {

// The maximum-weight one-to-one pairing of the rows and columns of `weight` (rows × columns, any
// shape; every entry ≥ 0, a pair of weight 0 being the same as no pair): the column of each row,
// −1 for none. O(n³) for n = max(rows, columns). Throws std::invalid_argument for a negative or
// non-finite weight.
std::vector<int> MaxWeightAssignment(const Eigen::MatrixXd& weight);

}  // namespace palletlab::recog
