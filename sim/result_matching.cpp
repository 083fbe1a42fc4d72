#include "sim/result_matching.h"

#include <algorithm>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>

namespace palletlab::sim {
namespace {

// Estimate indices by decreasing score; equal scores keep their order (deterministic).
std::vector<int> ByScore(const std::vector<double>& scores) {
  std::vector<int> order(scores.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return scores[a] > scores[b]; });
  return order;
}

}  // namespace

std::vector<int> MatchGreedy(const std::vector<double>& scores,
                             const Eigen::MatrixXd& errors,
                             double threshold) {
  if (errors.rows() != static_cast<Eigen::Index>(scores.size()))
    throw std::invalid_argument("MatchGreedy: errors must have one row per score");
  std::vector<int> estimate_of_truth(errors.cols(), -1);
  for (int e : ByScore(scores)) {
    int best = -1;
    double best_error = threshold;
    for (int g = 0; g < errors.cols(); ++g) {
      if (estimate_of_truth[g] != -1) continue;
      if (errors(e, g) < best_error) {
        best_error = errors(e, g);
        best = g;
      }
    }
    if (best != -1) estimate_of_truth[best] = e;
  }
  return estimate_of_truth;
}

std::vector<int> TopEstimatesPerObject(const std::vector<MatchEstimate>& estimates,
                                       const std::vector<MatchTruth>& truths) {
  std::map<int, int> targets_of_object;
  for (const MatchTruth& truth : truths) {
    if (truth.is_target) ++targets_of_object[truth.obj_id];
  }
  std::vector<double> scores;
  for (const MatchEstimate& estimate : estimates) scores.push_back(estimate.score);
  std::map<int, int> taken;
  std::vector<bool> keep(estimates.size(), false);
  for (int e : ByScore(scores)) {
    const int obj_id = estimates[e].obj_id;
    const auto it = targets_of_object.find(obj_id);
    if (it != targets_of_object.end() && taken[obj_id] < it->second) {
      ++taken[obj_id];
      keep[e] = true;
    }
  }
  std::vector<int> kept;
  for (size_t e = 0; e < keep.size(); ++e) {
    if (keep[e]) kept.push_back(static_cast<int>(e));
  }
  return kept;
}

IdentityResult ClassifyIdentity(const std::vector<MatchEstimate>& estimates,
                                const std::vector<MatchTruth>& truths) {
  const double infinity = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd distances(estimates.size(), truths.size());
  std::vector<double> scores;
  for (size_t e = 0; e < estimates.size(); ++e) {
    scores.push_back(estimates[e].score);
    for (size_t g = 0; g < truths.size(); ++g) {
      distances(e, g) = estimates[e].obj_id == truths[g].obj_id
                            ? (estimates[e].t_mm - truths[g].t_mm).norm()
                            : infinity;
    }
  }
  IdentityResult result;
  result.estimate_of_truth = MatchGreedy(scores, distances, infinity);
  result.truth_charged.assign(estimates.size(), -1);
  result.correct.assign(truths.size(), false);
  result.no_detection.assign(truths.size(), false);
  std::vector<bool> matched(estimates.size(), false);
  for (size_t g = 0; g < truths.size(); ++g) {
    if (result.estimate_of_truth[g] == -1) continue;
    matched[result.estimate_of_truth[g]] = true;
    result.correct[g] = truths[g].is_target;
  }
  std::vector<bool> charged(truths.size(), false);
  result.duplicate.assign(estimates.size(), false);
  for (size_t e = 0; e < estimates.size(); ++e) {
    if (matched[e]) continue;
    for (const MatchTruth& truth : truths) {
      if (truth.obj_id == estimates[e].obj_id) result.duplicate[e] = true;
    }
    if (result.duplicate[e]) continue;
    ++result.incorrect;
    double nearest = infinity;
    for (size_t g = 0; g < truths.size(); ++g) {
      const double distance = (estimates[e].t_mm - truths[g].t_mm).norm();
      if (truths[g].is_target && (result.truth_charged[e] == -1 || distance < nearest)) {
        nearest = distance;
        result.truth_charged[e] = static_cast<int>(g);
      }
    }
    if (result.truth_charged[e] != -1) charged[result.truth_charged[e]] = true;
  }
  for (size_t g = 0; g < truths.size(); ++g)
    result.no_detection[g] = truths[g].is_target && !result.correct[g] && !charged[g];
  return result;
}

std::ostream& operator<<(std::ostream& os, const MatchEstimate& estimate) {
  return os << "MatchEstimate{obj_id=" << estimate.obj_id << ", score=" << estimate.score
            << ", t_mm=" << estimate.t_mm.transpose() << "}";
}

std::ostream& operator<<(std::ostream& os, const MatchTruth& truth) {
  return os << "MatchTruth{obj_id=" << truth.obj_id << ", is_target=" << truth.is_target
            << ", t_mm=" << truth.t_mm.transpose() << "}";
}

std::ostream& operator<<(std::ostream& os, const IdentityResult& result) {
  os << "IdentityResult{incorrect=" << result.incorrect << ", estimate_of_truth=[";
  for (size_t g = 0; g < result.estimate_of_truth.size(); ++g)
    os << (g ? ", " : "") << result.estimate_of_truth[g];
  return os << "]}";
}

}  // namespace palletlab::sim
