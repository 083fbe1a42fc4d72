#include "recog/linear_assignment.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace palletlab::recog {

// Hand-written because neither Eigen nor OpenCV has a public linear assignment solver: the
// Hungarian method with potentials (Kuhn–Munkres, O(n³)) on the square cost matrix −weight.
std::vector<int> MaxWeightAssignment(const Eigen::MatrixXd& weight) {
  if (!weight.allFinite() || (weight.array() < 0.0).any()) {
    throw std::invalid_argument("MaxWeightAssignment: weights must be finite and >= 0");
  }
  const int n = static_cast<int>(std::max(weight.rows(), weight.cols()));
  const auto cost = [&](int r, int c) {
    return r < weight.rows() && c < weight.cols() ? -weight(r, c) : 0.0;
  };
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // 1-based: row_of_column[0] is the row being inserted.
  std::vector<double> u(n + 1, 0.0), v(n + 1, 0.0);
  std::vector<int> row_of_column(n + 1, 0), way(n + 1, 0);
  for (int r = 1; r <= n; ++r) {
    row_of_column[0] = r;
    int c0 = 0;
    std::vector<double> min_v(n + 1, kInf);
    std::vector<bool> used(n + 1, false);
    do {
      used[c0] = true;
      const int r0 = row_of_column[c0];
      double delta = kInf;
      int c1 = 0;
      for (int c = 1; c <= n; ++c) {
        if (used[c]) continue;
        const double reduced = cost(r0 - 1, c - 1) - u[r0] - v[c];
        if (reduced < min_v[c]) {
          min_v[c] = reduced;
          way[c] = c0;
        }
        if (min_v[c] < delta) {
          delta = min_v[c];
          c1 = c;
        }
      }
      for (int c = 0; c <= n; ++c) {
        if (used[c]) {
          u[row_of_column[c]] += delta;
          v[c] -= delta;
        } else {
          min_v[c] -= delta;
        }
      }
      c0 = c1;
    } while (row_of_column[c0] != 0);
    do {
      const int c1 = way[c0];
      row_of_column[c0] = row_of_column[c1];
      c0 = c1;
    } while (c0 != 0);
  }
  std::vector<int> column_of_row(weight.rows(), -1);
  for (int c = 1; c <= n; ++c) {
    const int r = row_of_column[c] - 1;
    if (r < weight.rows() && c - 1 < weight.cols() && weight(r, c - 1) > 0.0) {
      column_of_row[r] = c - 1;
    }
  }
  return column_of_row;
}

}  // namespace palletlab::recog
