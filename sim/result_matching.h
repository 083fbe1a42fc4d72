// Matching the estimates of one image to its ground-truth instances (DESIGN §4.4): BOP's greedy
// matching by score (an estimate takes the unmatched instance of its object with the smallest
// error below the threshold), and the identity classification of thesis §6.1 — correct (the
// right part among the accepted hypotheses), incorrect (a wrong part accepted), no detection —
// generalised from the thesis's one-part scenes to several parts per image.
#pragma once

#include <Eigen/Core>
#include <ostream>
#include <vector>

namespace palletlab::sim {

// One estimate of an image as matching sees it.
struct MatchEstimate {
  int obj_id = 0;
  double score = 0.0;
  Eigen::Vector3d t_mm = Eigen::Vector3d::Zero();  // position, left camera frame
};

// One ground-truth instance of an image.
struct MatchTruth {
  int obj_id = 0;
  bool is_target = true;  // BOP: visib_fract >= the target threshold
  Eigen::Vector3d t_mm = Eigen::Vector3d::Zero();
};

// BOP's matching for one error threshold: estimates in decreasing score (ties by index) each
// take, among the not yet matched instances, the one of smallest error that is below
// `threshold`; `errors(e, g)` is +inf where estimate e and instance g cannot match (other
// object). Returns for each instance the estimate matched to it, −1 for none. An estimate
// matched to a non-target is consumed but counts for nothing (the caller looks at targets only).
std::vector<int> MatchGreedy(const std::vector<double>& scores,
                             const Eigen::MatrixXd& errors,
                             double threshold);

// The estimates BOP evaluates for pose: per object, the `n` best-scored where n is the number of
// target instances of that object in the image. Returns estimate indices in input order.
std::vector<int> TopEstimatesPerObject(const std::vector<MatchEstimate>& estimates,
                                       const std::vector<MatchTruth>& truths);

// Thesis §6.1 per image, with several instances: an estimate is matched (greedy by score) to
// the nearest unmatched instance of its object; a target so matched is correct. An unmatched
// estimate of a part that is in the image (all its instances taken) is a duplicate: the right
// part, so not incorrect in the thesis's sense (BOP would call it a false positive). Any other
// unmatched estimate is incorrect and is charged to the nearest target of any object (the row
// of the confusion matrix; −1 when the image has no target). A target neither correct nor
// charged an incorrect estimate is "no detection". Estimates matched to non-targets are
// ignored. For one part per image this is exactly the thesis's count.
struct IdentityResult {
  std::vector<int> estimate_of_truth;  // per instance: matched estimate, −1 for none
  std::vector<int> truth_charged;      // per estimate: the target charged if incorrect, else −1
  std::vector<bool> duplicate;         // per estimate
  std::vector<bool> correct;           // per instance (false for non-targets)
  std::vector<bool> no_detection;      // per instance (false for non-targets)
  int incorrect = 0;                   // estimates of parts not in the image
};

IdentityResult ClassifyIdentity(const std::vector<MatchEstimate>& estimates,
                                const std::vector<MatchTruth>& truths);

std::ostream& operator<<(std::ostream& os, const MatchEstimate& estimate);
std::ostream& operator<<(std::ostream& os, const MatchTruth& truth);
std::ostream& operator<<(std::ostream& os, const IdentityResult& result);

}  // namespace palletlab::sim
