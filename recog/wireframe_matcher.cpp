#include "recog/wireframe_matcher.h"

#include <spdlog/spdlog.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <numeric>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "recog/rigid_fit.h"
#include "recog/table_snap.h"
#include "recog/visible_coverage.h"

namespace palletlab::recog {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Runs body(i) for i in [0, count); every i writes only its own slot, so the result is the same
// for any thread count.
template <typename Body>
void ForEachHypothesis(int num_threads, size_t count, const Body& body) {
  if (num_threads == 1 || count < 2) {
    for (size_t i = 0; i < count; ++i) body(i);
    return;
  }
  tbb::task_arena arena(num_threads == 0 ? tbb::task_arena::automatic : num_threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, count),
                      [&](const tbb::blocked_range<size_t>& range) {
                        for (size_t i = range.begin(); i != range.end(); ++i) body(i);
                      });
  });
}

double SharedEvidence(const HypothesisMatch& a, const HypothesisMatch& b) {
  double shared = 0.0;
  for (size_t f = 0; f < a.evidence_mm.size(); ++f)
    shared += std::min(a.evidence_mm[f], b.evidence_mm[f]);
  return shared;
}

// MatcherOptions::min_silhouette_coverage: whether the hypothesis is seen by the silhouette lines
// of its cylinders alone and observed lines run along too little of the outline its pose
// predicts (two limbs fit any solid of revolution of their radius; where its outline goes on
// past the observed lines, it is another one).
bool SilhouetteOnly(const MatcherOptions& options, const HypothesisMatch& match) {
  return options.min_silhouette_coverage > 0.0 && match.matched_circles == 0 &&
         match.limb_support_mm >= options.silhouette_only_fraction * match.support_mm;
}

// `limb_coverage`: ComputeLimbCoverage at `cam_from_part` when the caller has it already.
bool PoorSilhouetteOnly(const MatcherOptions& options,
                        const PreparedObservation& observation,
                        const MatcherModel& model,
                        const Eigen::Isometry3d& cam_from_part,
                        const HypothesisMatch& match,
                        const std::optional<VisibleCoverage>& limb_coverage = std::nullopt) {
  if (!SilhouetteOnly(options, match)) return false;
  return (limb_coverage ? *limb_coverage
                        : ComputeLimbCoverage(options, observation, model, cam_from_part))
             .Fraction() < options.min_silhouette_coverage;
}

// MatcherOptions::distinctive_evidence_decides: whether the challenger wins a conflict on the
// features each of the two models predicts and the other does not (`challenger`, `holder`: their
// ComputeDistinctiveCoverage), or nothing when those leave it open: observed lengths within
// `resolution_mm` of each other, or the one with more covering less than `min_fraction` of what
// it predicts.
std::optional<bool> ChallengerWinsOnDistinctiveEvidence(const VisibleCoverage& challenger,
                                                        const VisibleCoverage& holder,
                                                        double resolution_mm,
                                                        double min_fraction) {
  if (std::abs(challenger.observed_mm - holder.observed_mm) <= resolution_mm) return std::nullopt;
  const bool challenger_has_more = challenger.observed_mm > holder.observed_mm;
  const VisibleCoverage& more = challenger_has_more ? challenger : holder;
  if (more.Fraction() < min_fraction) return std::nullopt;
  return challenger_has_more;
}

// The state of one hypothesis through the testing stages.
struct Candidate {
  Hypothesis hypothesis;
  HypothesisMatch match;
  bool alive = true;
  double rival_support_mm = 0.0;  // best conflicting hypothesis of another model (§7.6.4)
  // VisibleCoverage::Fraction at the current pose, when the coverage check computed it.
  std::optional<double> coverage;
  // PoorSilhouetteOnly at the current pose and match, when the removal computed it. Both are
  // kept over a refinement round that leaves the pose as it is (a single-limb hypothesis after
  // its axial slide): the match, and so the verdicts, are then the same.
  std::optional<bool> poor_outline;
  // Won a conflict against a hypothesis of another model on the whole coverage alone, neither
  // having observed distinctive features (MatcherOptions::reject_ambiguous).
  bool ambiguous = false;
};

// MatcherOptions::final_table_below_factor: whether an accepted part's lowest point lies deeper
// below the table than a part resting on it can (before the table snap). Not for a part seen by
// a single circle whose rotation about it is unresolved: that turn, and with it the lowest point,
// is arbitrary. (A solid of revolution about that circle's axis is resolved: TestCandidate.)
bool SunkIntoTable(const MatcherOptions& options, const Candidate& c) {
  return options.final_table_below_factor > 0.0 && !c.hypothesis.rotation_unresolved &&
         c.match.lowest_height_mm &&
         *c.match.lowest_height_mm < -options.final_table_below_factor * options.scale_mm;
}

// MatcherOptions::max_silhouette_only_float_r: whether an accepted part seen mostly by its
// silhouette lines (floating_limb_fraction) lies higher above the table than one resting on it
// (before the table snap).
bool FloatsOnSilhouettes(const MatcherOptions& options, const Candidate& c) {
  return options.max_silhouette_only_float_r > 0.0 && c.match.matched_circles == 0 &&
         c.match.limb_support_mm >= options.floating_limb_fraction * c.match.support_mm &&
         c.match.lowest_height_mm &&
         *c.match.lowest_height_mm > options.max_silhouette_only_float_r * options.scale_mm;
}

// MatcherOptions::max_float_r: whether an accepted part's lowest point lies higher above the
// table than a part resting on it can (before the table snap). Not for a part whose rotation
// about its one circle is unresolved, as SunkIntoTable.
bool FloatsAboveTable(const MatcherOptions& options, const Candidate& c) {
  return options.max_float_r > 0.0 && !c.hypothesis.rotation_unresolved &&
         c.match.lowest_height_mm &&
         *c.match.lowest_height_mm > options.max_float_r * options.scale_mm;
}

class Removal {
 public:
  Removal(const MatcherOptions& options,
          const std::vector<MatcherModel>& models,
          const PreparedObservation& observation,
          bool has_table,
          MatcherStats& stats)
      : options_(options),
        models_(models),
        observation_(observation),
        has_table_(has_table),
        stats_(stats) {}

  // Bad matches (eq. 82, 85–86), then conflicts (eq. 83–84) unless `bad_only`.
  void Run(std::vector<Candidate>& candidates, bool bad_only = false) const {
    for (Candidate& c : candidates) {
      if (!c.alive) continue;
      if (c.match.support_mm <
              options_.min_support_fraction * models_[c.hypothesis.model].length_mm ||
          c.match.support_mm <= 0.0) {
        c.alive = false;
        ++stats_.rejected_support;
      } else if (!c.match.within_table_limits) {
        c.alive = false;
        ++stats_.rejected_table;
      }
    }
    if (bad_only) return;
    // Not in the thesis: negative evidence (MatcherOptions::min_visible_coverage and, for a
    // solid of revolution seen by its silhouette lines alone, min_silhouette_coverage) as more
    // bad-match criteria, so that a hypothesis predicting many unobserved edges is gone before
    // it can win a conflict against the right one on its support (eq. 84).
    // The silhouette check first, here and on acceptance (WireframeMatcher::Match): it is the
    // cheaper one (only hypotheses seen by silhouette lines alone), and a hypothesis failing
    // both is counted as rejected_silhouette either way.
    ForEachHypothesis(options_.num_threads, candidates.size(), [&](size_t i) {
      Candidate& c = candidates[i];
      if (!c.alive || c.poor_outline) return;
      c.poor_outline = PoorSilhouetteOnly(  // each i writes its own slot
          options_,
          observation_,
          models_[c.hypothesis.model],
          c.hypothesis.cam_from_part,
          c.match);
    });
    for (size_t i = 0; i < candidates.size(); ++i) {
      if (candidates[i].alive && *candidates[i].poor_outline) {
        candidates[i].alive = false;
        ++stats_.rejected_silhouette;
      }
    }
    if (options_.min_visible_coverage > 0.0) {
      std::vector<char> low(candidates.size(), 0);
      ForEachHypothesis(options_.num_threads, candidates.size(), [&](size_t i) {
        Candidate& c = candidates[i];
        if (!c.alive) return;
        if (!c.coverage) {
          c.coverage =  // each i writes its own slot
              ComputeVisibleCoverage(
                  options_, observation_, models_[c.hypothesis.model], c.hypothesis.cam_from_part)
                  .Fraction();
        }
        low[i] = *c.coverage < options_.min_visible_coverage;
      });
      for (size_t i = 0; i < candidates.size(); ++i) {
        if (low[i]) {
          candidates[i].alive = false;
          ++stats_.rejected_coverage;
        }
      }
    }
    ResolveConflicts(candidates);
  }

  // Greedy in order of support: a candidate survives only if it wins against every kept
  // hypothesis it shares evidence with; if it wins against all of them they are dropped.
  void ResolveConflicts(std::vector<Candidate>& candidates) const {
    const std::vector<size_t> order = BySupport(candidates);
    std::vector<size_t> kept;
    const double threshold = options_.max_overlap_fraction * observation_.total_length_mm;
    // Conflicts the whole coverage decided without distinctive evidence: (winner, loser) of
    // the comparison, which need not be the survivor (a candidate that wins one such comparison
    // may lose another clearly and go).
    std::vector<std::pair<size_t, size_t>> ambiguous_pairs;
    for (const size_t c : order) {
      std::vector<size_t> conflicts;
      bool wins_all = true;
      for (const size_t k : kept) {
        if (SharedEvidence(candidates[c].match, candidates[k].match) <= threshold) continue;
        conflicts.push_back(k);
        const Verdict verdict = Compare(candidates[c], candidates[k]);
        if (!verdict.challenger_wins) wins_all = false;
        if (verdict.ambiguous) {
          ambiguous_pairs.emplace_back(verdict.challenger_wins ? c : k,
                                       verdict.challenger_wins ? k : c);
        }
      }
      for (const size_t k : conflicts) {
        const size_t winner = wins_all ? c : k;
        const size_t loser = wins_all ? k : c;
        if (candidates[winner].hypothesis.model != candidates[loser].hypothesis.model) {
          candidates[winner].rival_support_mm =
              std::max(candidates[winner].rival_support_mm, candidates[loser].match.support_mm);
        }
      }
      if (!wins_all) {
        candidates[c].alive = false;
        ++stats_.rejected_conflict;
        continue;
      }
      for (const size_t k : conflicts) {
        candidates[k].alive = false;
        ++stats_.rejected_conflict;
        kept.erase(std::find(kept.begin(), kept.end(), k));
      }
      kept.push_back(c);
    }
    // A candidate that survives by such a comparison's verdict alone is flagged.
    for (const auto& [winner, loser] : ambiguous_pairs) {
      if (candidates[winner].alive && !candidates[loser].alive) candidates[winner].ambiguous = true;
    }
  }

  // Rigidity (§5.7.2): no two accepted parts in the same space, tested on their bounding boxes.
  void Rigidity(std::vector<Candidate>& candidates) const {
    const std::vector<size_t> order = BySupport(candidates);
    std::vector<size_t> kept;
    for (const size_t c : order) {
      bool collides = false;
      for (const size_t k : kept) {
        if (BoxOverlap(candidates[c], candidates[k]) > options_.close_support_fraction) {
          collides = true;
          break;
        }
      }
      if (collides) {
        candidates[c].alive = false;
        ++stats_.rejected_rigidity;
      } else {
        kept.push_back(c);
      }
    }
  }

  void SecondBest(std::vector<Candidate>& candidates) const {
    for (Candidate& c : candidates) {
      if (c.alive &&
          c.rival_support_mm >= (1.0 - options_.second_best_margin) * c.match.support_mm) {
        c.alive = false;
        ++stats_.rejected_second_best;
      }
    }
  }

 private:
  static std::vector<size_t> BySupport(const std::vector<Candidate>& candidates) {
    std::vector<size_t> order;
    for (size_t i = 0; i < candidates.size(); ++i) {
      if (candidates[i].alive) order.push_back(i);
    }
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return candidates[a].match.support_mm > candidates[b].match.support_mm;
    });
    return order;
  }

  // The outcome of one conflict (eq. 84). `ambiguous`: the whole coverage decided between two
  // models of which neither has observed distinctive features, though both predict some
  // (MatcherOptions::reject_ambiguous).
  struct Verdict {
    bool challenger_wins = false;
    bool ambiguous = false;
  };

  // eq. 84: the better supported wins unless the supports are within δ3; then the table score.
  Verdict Compare(const Candidate& challenger, const Candidate& holder) const {
    const double s_c = challenger.match.support_mm;
    const double s_h = holder.match.support_mm;
    const double relative = (s_h - s_c) / std::max(s_h, s_c);
    if (relative > options_.close_support_fraction) return {};
    // The table score decides when it tells the two apart: scores further apart than that of a
    // lowest point r above the table (β r²). Above the table that is a height difference of
    // about r; below it, where eq. 87 weighs depth α/β = 10 times more, about r/3 (a block 3.4 mm
    // below the table beat a pin 3.8 mm below on main-job frame 35 at a coverage threshold of
    // 0.25). Comparing the heights themselves, |Δh| > r, was measured and lost a part on the main
    // job at the default threshold (51 → 50 correct), so the rule stays the score's.
    const double table_resolution =
        options_.table_weight_above * options_.scale_mm * options_.scale_mm;
    if (has_table_ &&
        std::abs(challenger.match.table_score - holder.match.table_score) > table_resolution) {
      return {.challenger_wins = challenger.match.table_score < holder.match.table_score};
    }
    // Not in the thesis: then the closer fit (mean distance of the matched features, e.g. a
    // circle of the right radius over one 1 mm smaller), then the model explained more
    // completely (support relative to the model length).
    const double distance_resolution = 0.1 * options_.scale_mm;
    if (std::abs(challenger.match.mean_distance_mm - holder.match.mean_distance_mm) >
        distance_resolution) {
      return {.challenger_wins = challenger.match.mean_distance_mm < holder.match.mean_distance_mm};
    }
    // With the coverage check on, the model explained more completely is the one with more of
    // its predicted visible features observed (e.g. a dovetail block over a stepped block of the
    // same size on the same four edges); otherwise support relative to the whole model length.
    if (challenger.coverage && holder.coverage) {
      // Not in the thesis (MatcherOptions::reject_ambiguous): two models on the same observed
      // edges, neither with observed features of its own (those the other model does not
      // predict there), are told apart by nothing observed; the whole coverage then favours the
      // model that predicts less unobserved, which need not be the right one. When one has
      // clearly more of its own observed, that decides instead
      // (MatcherOptions::distinctive_evidence_decides).
      Verdict verdict{.challenger_wins = *challenger.coverage > *holder.coverage};
      if ((options_.reject_ambiguous || options_.distinctive_evidence_decides) &&
          challenger.hypothesis.model != holder.hypothesis.model) {
        const MatcherModel& mc = models_[challenger.hypothesis.model];
        const MatcherModel& mh = models_[holder.hypothesis.model];
        const VisibleCoverage own_c =
            ComputeDistinctiveCoverage(options_,
                                       observation_,
                                       mc,
                                       challenger.hypothesis.cam_from_part,
                                       mh,
                                       holder.hypothesis.cam_from_part);
        const VisibleCoverage own_h =
            ComputeDistinctiveCoverage(options_,
                                       observation_,
                                       mh,
                                       holder.hypothesis.cam_from_part,
                                       mc,
                                       challenger.hypothesis.cam_from_part);
        if (options_.debug) {
          std::ostringstream text;
          text << own_c << " against " << own_h;
          spdlog::info("matcher: distinctive '{}' against '{}': {}", mc.name, mh.name, text.str());
        }
        const double resolution = options_.min_distinctive_observed_r * options_.scale_mm;
        verdict.ambiguous = options_.reject_ambiguous && own_c.observed_mm < resolution &&
                            own_h.observed_mm < resolution &&
                            own_c.predicted_visible_mm >= resolution &&
                            own_h.predicted_visible_mm >= resolution;
        if (options_.distinctive_evidence_decides) {
          if (const std::optional<bool> wins = ChallengerWinsOnDistinctiveEvidence(
                  own_c, own_h, resolution, options_.min_distinctive_evidence_fraction)) {
            verdict.challenger_wins = *wins;
          }
        }
      }
      return verdict;
    }
    return {.challenger_wins =
                challenger.match.support_mm / models_[challenger.hypothesis.model].length_mm >
                holder.match.support_mm / models_[holder.hypothesis.model].length_mm};
  }

  // Largest fraction of either box's volume inside the other, from a 6×6×6 grid of cell
  // centres (oriented boxes: the exact intersection volume would need a polyhedron clipper).
  double BoxOverlap(const Candidate& a, const Candidate& b) const {
    return std::max(InsideFraction(a, b), InsideFraction(b, a));
  }

  double InsideFraction(const Candidate& a, const Candidate& b) const {
    constexpr int kCells = 6;
    const MatcherModel& ma = models_[a.hypothesis.model];
    const MatcherModel& mb = models_[b.hypothesis.model];
    const Eigen::Isometry3d b_from_a =
        b.hypothesis.cam_from_part.inverse() * a.hypothesis.cam_from_part;
    const Eigen::Vector3d size = ma.box_max_mm - ma.box_min_mm;
    int inside = 0;
    for (int i = 0; i < kCells; ++i) {
      for (int j = 0; j < kCells; ++j) {
        for (int k = 0; k < kCells; ++k) {
          const Eigen::Vector3d cell((i + 0.5) / kCells, (j + 0.5) / kCells, (k + 0.5) / kCells);
          const Eigen::Vector3d p = b_from_a * (ma.box_min_mm + size.cwiseProduct(cell));
          if ((p.array() > mb.box_min_mm.array()).all() &&
              (p.array() < mb.box_max_mm.array()).all()) {
            ++inside;
          }
        }
      }
    }
    return static_cast<double>(inside) / (kCells * kCells * kCells);
  }

  const MatcherOptions& options_;
  const std::vector<MatcherModel>& models_;
  const PreparedObservation& observation_;
  bool has_table_;
  MatcherStats& stats_;
};

// Whether the model is a solid of revolution about the axis of its circle `circle_index`, so that
// the rotation about it needs no resolving.
bool RevolvesAbout(const MatcherModel& model, int circle_index) {
  const cad::Circle3d& circle = model.wireframe.circles[circle_index];
  const Eigen::Vector3d n = circle.normal.normalized();
  for (const cad::ContinuousSymmetry& axis : model.wireframe.symmetries.continuous) {
    const Eigen::Vector3d k = axis.axis.normalized();
    if (k.cross(n).norm() < 1e-6 && (circle.centre_mm - axis.offset_mm).cross(k).norm() < 1e-6) {
      return true;
    }
  }
  return false;
}

// Tests the hypothesis; one from a single circle at options.unresolved_rotation_steps rotations
// about the circle's axis, keeping the best supported (the first on ties). Returns the tests run.
int TestCandidate(const MatcherOptions& options,
                  const PreparedObservation& observation,
                  const MatcherModel& model,
                  const std::optional<TablePlane>& table_in_cam,
                  bool resolve_rotation,
                  Candidate& c) {
  c.match = TestHypothesis(options, observation, model, c.hypothesis.cam_from_part, table_in_cam);
  if (!resolve_rotation || !c.hypothesis.rotation_unresolved) return 1;
  if (RevolvesAbout(model, c.hypothesis.model_circle)) {
    // Every turn about the axis is the same pose up to the model's symmetry: nothing is left
    // unresolved, and the pose may be put on the table or judged sunk like any other.
    c.hypothesis.rotation_unresolved = false;
    return 1;
  }
  if (options.unresolved_rotation_steps < 2) return 1;
  const cad::Circle3d& circle = model.wireframe.circles[c.hypothesis.model_circle];
  const Eigen::Isometry3d generated = c.hypothesis.cam_from_part;
  double lowest_support = c.match.support_mm;
  for (int step = 1; step < options.unresolved_rotation_steps; ++step) {
    const double angle = 2.0 * std::numbers::pi * step / options.unresolved_rotation_steps;
    Eigen::Isometry3d about_axis = Eigen::Isometry3d::Identity();
    about_axis.linear() = Eigen::AngleAxisd(angle, circle.normal.normalized()).toRotationMatrix();
    about_axis.translation() = circle.centre_mm - about_axis.linear() * circle.centre_mm;
    const Eigen::Isometry3d pose = generated * about_axis;
    HypothesisMatch match = TestHypothesis(options, observation, model, pose, table_in_cam);
    lowest_support = std::min(lowest_support, match.support_mm);
    if (match.support_mm > c.match.support_mm) {
      c.match = std::move(match);
      c.hypothesis.cam_from_part = pose;
    }
  }
  // Resolved when the rotation made a difference to the support.
  if (c.match.support_mm > lowest_support) c.hypothesis.rotation_unresolved = false;
  return options.unresolved_rotation_steps;
}

}  // namespace

std::vector<MatcherModel> PrepareModels(const std::vector<cad::Part>& parts) {
  std::vector<MatcherModel> models;
  models.reserve(parts.size());
  for (const cad::Part& part : parts)
    models.push_back(PrepareModel(part.name, part.obj_id, part.wireframe, part.mesh));
  return models;
}

WireframeMatcher::WireframeMatcher(const MatcherOptions& options, std::vector<MatcherModel> models)
    : options_(options), models_(std::move(models)) {
  options_.Check();
  stable_poses_.resize(models_.size());
  if (options_.table_snap.max_tilt_rad <= 0.0) return;
  for (size_t m = 0; m < models_.size(); ++m) {
    if (models_[m].mesh.triangles.empty()) continue;
    try {
      stable_poses_[m] = cad::ComputeStablePoses({}, models_[m].mesh);
    } catch (const std::invalid_argument& error) {
      // A mesh that bounds no solid: its parts are reported as matched, not put on the table.
      spdlog::warn(
          "matcher: parts '{}' are not put on the table: {}", models_[m].name, error.what());
    } catch (const std::runtime_error& error) {
      spdlog::warn(
          "matcher: parts '{}' are not put on the table: {}", models_[m].name, error.what());
    }
  }
}

namespace {

// SlideToBestCoverage rejects a hypothesis whose best coarse-step coverage is below
// kSlidePruneFraction of options.min_visible_coverage: the removal after the slide would reject
// such a hypothesis anyway (its exact coverage at the fine best is within a few per cent of the
// coarse best: the fine best is within 2 mm of a coarse step, and a sample moved 2 mm along the
// axis stays within r = 4 mm of what supported it); the margin of one half covers the coarse steps'
// approximate self-occlusion. Most single-limb hypotheses (lines that are no silhouette of the
// part) end here, before the fine steps' self-occlusion and the removal's two coverages.
constexpr double kSlidePruneFraction = 0.5;

// What SlideToBestCoverage gives.
struct SlideResult {
  Eigen::Isometry3d cam_from_part;
  // VisibleCoverage::Fraction at cam_from_part when the slide computed it exactly (the best of
  // the fine steps is their centre, whose self-occlusion they use).
  std::optional<double> coverage;
};

// `cam_from_part` moved along the axis of the model's first cylinder to where the visible-feature
// coverage is highest: over ± half the cylinder in 4 mm steps (the scale r), then ± 3 mm in 1 mm
// steps about the best. For a hypothesis from one silhouette line, whose fuzzy ends fix the
// position along the axis badly. The cylinders of a solid of revolution share its axis, so the
// first gives the direction; its length only sets the range of the search. Nothing when the
// coarse steps' best coverage is below kSlidePruneFraction of options.min_visible_coverage.
//
// `low_shift_mm`, `high_shift_mm`: the range of the coarse steps (the 4 mm steps from 0 that lie
// in it); ∓ half the cylinder for one hypothesis, the union of those of a group of hypotheses
// on the same axis line (SlideGroups).
std::optional<SlideResult> SlideToBestCoverage(const MatcherOptions& options,
                                               const PreparedObservation& observation,
                                               const MatcherModel& model,
                                               const Eigen::Isometry3d& cam_from_part,
                                               double low_shift_mm,
                                               double high_shift_mm) {
  const ModelCylinder& cylinder = model.cylinders.front();
  const Eigen::Vector3d axis = cam_from_part.linear() * cylinder.axis;
  double best = -1.0;
  double best_shift_mm = 0.0;
  const auto shifted_by = [&](double shift_mm) {
    Eigen::Isometry3d shifted = cam_from_part;
    shifted.translation() += shift_mm * axis;
    return shifted;
  };
  const auto try_shift = [&](double shift_mm, const std::vector<const FeatureSample*>* visible) {
    const double fraction =
        CoverageOfSamples(options, observation, *visible, shifted_by(shift_mm)).Fraction();
    if (fraction > best) {
      best = fraction;
      best_shift_mm = shift_mm;
    }
  };
  // The coarse steps reuse the self-occlusion of the unshifted pose: a shift of at most about the
  // part's length (half of it for one hypothesis, up to three quarters over the union range of a
  // group, SlideGroups) changes the view of it by a few degrees (the camera is ~0.6 m away), which
  // moves few samples across the part's own outline, and the visibility test is nearly all the
  // cost. The fine steps reuse that of the coarse best (a shift of <= 3 mm turns the view by < 0.3
  // deg); the coverage the pose is finally tested with (the removal's) is exact.
  const auto visible_at = [&](double shift_mm) {
    return VisibleFeatureSamples(model, shifted_by(shift_mm).inverse().translation());
  };
  const std::vector<const FeatureSample*> visible = visible_at(0.0);
  const int first_step = -static_cast<int>(-low_shift_mm / 4.0);
  const int last_step = static_cast<int>(high_shift_mm / 4.0);
  for (int step = first_step; step <= last_step; ++step) try_shift(4.0 * step, &visible);
  if (best < kSlidePruneFraction * options.min_visible_coverage) return std::nullopt;
  const double centre_mm = best_shift_mm;
  const std::vector<const FeatureSample*> visible_at_centre =
      centre_mm == 0.0 ? visible : visible_at(centre_mm);
  best = -1.0;  // the coarse best competes with the fine steps on the same samples
  for (const double fine : {0.0, -3.0, -2.0, -1.0, 1.0, 2.0, 3.0}) {
    try_shift(centre_mm + fine, &visible_at_centre);
  }
  SlideResult slid{shifted_by(best_shift_mm), std::nullopt};
  if (best_shift_mm == centre_mm) slid.coverage = best;
  return slid;
}

// The single-limb hypotheses to slide (indices into `candidates`) in groups that differ only by
// a shift along their common axis: the same model and rotation, translations apart along the
// axis of its first cylinder (AddCylinderHypotheses places a short line's cylinder centred on
// it and flush with either end). Their slides would search overlapping ranges of one line for
// the same pose; one slide of the first over the union of the ranges replaces them. Each group
// is listed with the shift of every member from the first, mm.
struct SlideGroup {
  std::vector<size_t> members;
  std::vector<double> shifts_mm;
};

std::vector<SlideGroup> SlideGroups(const std::vector<Candidate>& candidates,
                                    const std::vector<MatcherModel>& models,
                                    const std::vector<size_t>& to_slide) {
  std::vector<SlideGroup> groups;
  for (const size_t i : to_slide) {
    const Hypothesis& h = candidates[i].hypothesis;
    const Eigen::Vector3d axis = h.cam_from_part.linear() * models[h.model].cylinders.front().axis;
    bool placed = false;
    for (SlideGroup& group : groups) {
      const Hypothesis& first = candidates[group.members.front()].hypothesis;
      if (first.model != h.model ||
          !first.cam_from_part.linear().isApprox(h.cam_from_part.linear(), 1e-12)) {
        continue;
      }
      const Eigen::Vector3d offset =
          h.cam_from_part.translation() - first.cam_from_part.translation();
      const double along_mm = offset.dot(axis);
      if ((offset - along_mm * axis).norm() > 1e-6) continue;
      group.members.push_back(i);
      group.shifts_mm.push_back(along_mm);
      placed = true;
      break;
    }
    if (!placed) groups.push_back({{i}, {0.0}});
  }
  return groups;
}

// The pose of `c` resting on the table in its nearest stable pose (recog/table_snap.h): fitted to
// its point pairs, re-tested for the pairs at the resting pose and fitted again (the pairs are
// projections onto the model lines at the pose they were found at). Nothing when no stable pose
// is near, for a pose whose rotation about a circle's axis is unresolved (nothing fixes its yaw),
// or when the resting pose fits the pairs worse than options.table_snap allows or loses support.
struct RestingPart {
  // The pose of the turned frame when the part was turned about its continuous symmetry axis
  // (StablePoseMatch): the same part, and the scores compare poses over the symmetries.
  Eigen::Isometry3d cam_from_part;
  int stable_pose = -1;
  double support_mm = 0.0;  // of the re-test at that pose
};

std::optional<RestingPart> RestOnTable(const MatcherOptions& options,
                                       const PreparedObservation& observation,
                                       const MatcherModel& model,
                                       const std::vector<cad::StablePose>& stable_poses,
                                       const TablePlane& table_in_cam,
                                       const Candidate& c) {
  if (c.hypothesis.rotation_unresolved || stable_poses.empty()) return std::nullopt;
  std::optional<cad::ContinuousSymmetry> symmetry;
  if (!model.wireframe.symmetries.continuous.empty())
    symmetry = model.wireframe.symmetries.continuous.front();
  const std::optional<StablePoseMatch> near = NearestStablePose(
      options.table_snap, stable_poses, table_in_cam, c.hypothesis.cam_from_part, symmetry);
  if (!near) return std::nullopt;
  const double free_rms = WeightedRmsResidual(c.hypothesis.cam_from_part,
                                              c.match.model_points_mm,
                                              c.match.observed_points_mm,
                                              c.match.weights);
  // The pairs of the turned pose (the same part): its model points are the turn's inverse of
  // the hypothesis's.
  HypothesisMatch match = c.match;
  const Eigen::Isometry3d turned_from_part = near->part_from_turned.inverse();
  for (Eigen::Vector3d& point : match.model_points_mm) point = turned_from_part * point;
  std::optional<TableSnapResult> fit;
  for (int round = 0; round < 2; ++round) {
    fit = FitOnTable(stable_poses[near->stable_pose],
                     table_in_cam,
                     match.model_points_mm,
                     match.observed_points_mm,
                     match.weights);
    if (!fit) return std::nullopt;
    match = TestHypothesis(options, observation, model, fit->cam_from_part, table_in_cam);
  }
  // Both residuals over the pairs each pose finds itself.
  const double resting_rms = WeightedRmsResidual(
      fit->cam_from_part, match.model_points_mm, match.observed_points_mm, match.weights);
  if (resting_rms > free_rms + options.table_snap.max_rms_increase_mm ||
      match.support_mm < c.match.support_mm * options.table_snap.min_resting_support_fraction) {
    return std::nullopt;
  }
  return RestingPart{fit->cam_from_part, near->stable_pose, match.support_mm};
}

// Whether `c` lies sunk into the table or floats above it (SunkIntoTable, FloatsOnSilhouettes,
// FloatsAboveTable) where the table snap cannot put it on the table. A right part's refined
// pose may sink or float several millimetres where stereo's depth error tilts it; resting, it
// lies on the table.
enum class OffTable { kNo, kSunk, kFloating };
OffTable OffTheTable(const MatcherOptions& options,
                     const PreparedObservation& observation,
                     const MatcherModel& model,
                     const std::vector<cad::StablePose>& stable_poses,
                     const TablePlane& table_in_cam,
                     const Candidate& c) {
  const bool sunk = SunkIntoTable(options, c);
  if (!sunk && !FloatsOnSilhouettes(options, c) && !FloatsAboveTable(options, c)) {
    return OffTable::kNo;
  }
  if (RestOnTable(options, observation, model, stable_poses, table_in_cam, c)) return OffTable::kNo;
  return sunk ? OffTable::kSunk : OffTable::kFloating;
}

// Rejects the candidates OffTheTable finds, counting them as rejected_sunk or rejected_floating.
void RejectOffTheTable(const MatcherOptions& options,
                       const PreparedObservation& observation,
                       const std::vector<MatcherModel>& models,
                       const std::vector<std::vector<cad::StablePose>>& stable_poses,
                       const TablePlane& table_in_cam,
                       Candidate& c,
                       MatcherStats& stats) {
  const OffTable off = OffTheTable(options,
                                   observation,
                                   models[c.hypothesis.model],
                                   stable_poses[c.hypothesis.model],
                                   table_in_cam,
                                   c);
  if (off == OffTable::kNo) return;
  c.alive = false;
  ++(off == OffTable::kSunk ? stats.rejected_sunk : stats.rejected_floating);
}

// One pass of Fig. 5-3 on `observed`: generation, testing, removal, refinement with removal.
// Returns the surviving hypotheses (evidence indexed by `observed`'s features).
std::vector<Candidate> RunPass(const MatcherOptions& options,
                               const std::vector<MatcherModel>& models,
                               const std::vector<std::vector<cad::StablePose>>& stable_poses,
                               const ObservedWireframe& observed,
                               const std::optional<TablePlane>& table_in_cam,
                               const Eigen::Vector3d& viewpoint_in_cam,
                               MatcherStats& stats) {
  Clock::time_point stage = Clock::now();
  const GenerationResult generation =
      GenerateHypotheses(options, observed, models, table_in_cam, viewpoint_in_cam);
  stats.generation.start_features += generation.stats.start_features;
  stats.generation.used_start_features += generation.stats.used_start_features;
  stats.generation.used_s2 = stats.generation.used_s2 || generation.stats.used_s2;
  stats.generation.feature_pairs += generation.stats.feature_pairs;
  stats.generation.outside_table += generation.stats.outside_table;
  stats.generation.passed_over_start_features += generation.stats.passed_over_start_features;
  stats.generation.symmetric_duplicates += generation.stats.symmetric_duplicates;
  stats.hypotheses += static_cast<int>(generation.hypotheses.size());
  const PreparedObservation observation = PrepareObservation(options, observed, viewpoint_in_cam);
  stats.generation_s += SecondsSince(stage);

  std::vector<Candidate> candidates;
  candidates.reserve(generation.hypotheses.size());
  for (const Hypothesis& h : generation.hypotheses)
    candidates.push_back({h, {}, true, 0.0, std::nullopt, std::nullopt, false});
  std::vector<int> tests(candidates.size(), 0);
  // Set in a refinement round for the candidates whose pose it left as it was.
  std::vector<char> unchanged(candidates.size(), 0);
  const auto test_all = [&](bool resolve_rotation) {
    ForEachHypothesis(options.num_threads, candidates.size(), [&](size_t i) {
      Candidate& c = candidates[i];
      if (!c.alive || unchanged[i]) return;  // the same pose gives the same match
      tests[i] += TestCandidate(
          options, observation, models[c.hypothesis.model], table_in_cam, resolve_rotation, c);
    });
  };

  stage = Clock::now();
  test_all(/*resolve_rotation=*/true);
  stats.testing_s += SecondsSince(stage);

  const Removal removal(options, models, observation, table_in_cam.has_value(), stats);
  stage = Clock::now();
  removal.Run(candidates,
              /*bad_only=*/options.refine_before_conflicts && options.refinement_rounds > 0);
  stats.removal_s += SecondsSince(stage);

  // Refinement (§5.8): re-estimate from all matched point pairs, re-test, remove; three times.
  for (int round = 0; round < options.refinement_rounds; ++round) {
    stage = Clock::now();
    std::vector<char> failed(candidates.size(), 0);
    std::vector<char> low_coverage(candidates.size(), 0);
    std::vector<char> to_slide(candidates.size(), 0);
    std::vector<char> merged(candidates.size(), 0);
    std::fill(unchanged.begin(), unchanged.end(), 0);
    ForEachHypothesis(options.num_threads, candidates.size(), [&](size_t i) {
      Candidate& c = candidates[i];
      if (!c.alive) return;
      const std::optional<RigidFitResult> fit =
          FitRigidTransform(c.match.model_points_mm, c.match.observed_points_mm, c.match.weights);
      if (!fit) {
        // Not in the thesis: a solid of revolution matched on one silhouette line alone (pairs
        // on one line: the rotation about it is free) keeps the pose it was generated with,
        // which the table fixes (MatcherOptions::single_limb_hypotheses), but for the position
        // along its axis, which the line's fuzzy ends fix badly: in the first round that is
        // moved, over ± half the cylinder in 4 mm steps (the scale r; over the union of those
        // ranges for the hypotheses on one axis line, SlideGroups) and then ± 3 mm in 1 mm
        // steps, to where the visible-feature coverage is highest (SlideToBestCoverage; pruned
        // when the coarse best is below kSlidePruneFraction of min_visible_coverage).
        const MatcherModel& model = models[c.hypothesis.model];
        if (!(options.single_limb_hypotheses && c.hypothesis.start_feature < 0 && table_in_cam &&
              c.match.matched_edges >= 1 && !model.cylinders.empty())) {
          failed[i] = 1;
        } else if (round == 0 && options.min_visible_coverage > 0.0) {
          to_slide[i] = 1;  // below, in SlideGroups
        } else {
          unchanged[i] = 1;  // its match and removal verdicts stay as they are
        }
        return;
      }
      c.hypothesis.cam_from_part = fit->target_from_source;
      c.coverage.reset();  // the pose changes
      c.poor_outline.reset();
    });
    std::vector<size_t> slide_list;
    for (size_t i = 0; i < candidates.size(); ++i) {
      if (to_slide[i]) slide_list.push_back(i);
    }
    const std::vector<SlideGroup> groups = SlideGroups(candidates, models, slide_list);
    ForEachHypothesis(options.num_threads, groups.size(), [&](size_t g) {
      const SlideGroup& group = groups[g];
      const size_t first = group.members.front();
      Candidate& c = candidates[first];
      const MatcherModel& model = models[c.hypothesis.model];
      const double half_mm = 0.5 * model.cylinders.front().length_mm;
      const auto [low, high] = std::minmax_element(group.shifts_mm.begin(), group.shifts_mm.end());
      const std::optional<SlideResult> slid = SlideToBestCoverage(
          options, observation, model, c.hypothesis.cam_from_part, *low - half_mm, *high + half_mm);
      if (!slid) {
        low_coverage[first] = 1;  // each group writes the slots of its own members
      } else {
        c.hypothesis.cam_from_part = slid->cam_from_part;
        c.coverage = slid->coverage;  // as ComputeVisibleCoverage there, or to be computed
        c.poor_outline.reset();
      }
      // A pruned group's other members are rejected for coverage as its first is (same axis
      // line, same search), not counted as merged.
      std::vector<char>& fate = slid ? merged : low_coverage;
      for (size_t m = 1; m < group.members.size(); ++m) fate[group.members[m]] = 1;
    });
    for (size_t i = 0; i < candidates.size(); ++i) {
      if (merged[i]) {
        candidates[i].alive = false;
        ++stats.merged_single_limb;
      } else if (failed[i]) {
        candidates[i].alive = false;
        ++stats.rejected_refinement;
      } else if (low_coverage[i]) {
        candidates[i].alive = false;
        ++stats.rejected_coverage;
      }
    }
    test_all(/*resolve_rotation=*/false);
    stats.refinement_s += SecondsSince(stage);
    stage = Clock::now();
    // Not in the thesis (MatcherOptions::rest_checks_in_refinement): the final table checks on
    // each refined pose too, before its conflicts, so that a wrong part sunk into the table
    // (a sleeve on a spool's flange face) cannot win one against the right part and be rejected
    // only at the end, leaving nothing.
    if (options.rest_checks_in_refinement && table_in_cam) {
      for (Candidate& c : candidates) {
        if (c.alive) {
          RejectOffTheTable(options, observation, models, stable_poses, *table_in_cam, c, stats);
        }
      }
    }
    removal.Run(candidates);
    stats.removal_s += SecondsSince(stage);
  }
  stats.tests += std::accumulate(tests.begin(), tests.end(), 0);
  if (options.debug) {
    // The best-supported hypothesis of every model at the end of the pass, kept or not.
    std::vector<int> best(models.size(), -1);
    for (size_t i = 0; i < candidates.size(); ++i) {
      const int m = candidates[i].hypothesis.model;
      if (best[m] < 0 || candidates[i].match.support_mm > candidates[best[m]].match.support_mm) {
        best[m] = static_cast<int>(i);
      }
    }
    for (size_t m = 0; m < models.size(); ++m) {
      if (best[m] < 0) continue;
      const Candidate& c = candidates[best[m]];
      std::ostringstream text;
      text << c.match;
      spdlog::info("matcher: best of '{}' ({}), coverage {}: {}",
                   models[m].name,
                   c.alive ? "kept" : "removed",
                   c.coverage ? *c.coverage : -1.0,
                   text.str());
    }
  }
  std::vector<Candidate> alive;
  for (Candidate& c : candidates) {
    if (c.alive) alive.push_back(std::move(c));
  }
  return alive;
}

// The features of `observed` that give no evidence to any of `accepted` (evidence indexed by
// `observed`), with `edge_origin`/`circle_origin` mapping them back to the original indices.
ObservedWireframe Unexplained(const ObservedWireframe& observed,
                              const std::vector<Candidate>& accepted,
                              std::vector<int>& edge_origin,
                              std::vector<int>& circle_origin) {
  ObservedWireframe residual;
  residual.vertices_mm = observed.vertices_mm;
  std::vector<int> new_edge_origin;
  std::vector<int> new_circle_origin;
  const size_t edge_count = observed.edges.size();
  const auto explained = [&](size_t feature) {
    for (const Candidate& c : accepted) {
      if (c.match.evidence_mm[feature] > 0.0) return true;
    }
    return false;
  };
  for (size_t e = 0; e < edge_count; ++e) {
    if (explained(e)) continue;
    residual.edges.push_back(observed.edges[e]);
    new_edge_origin.push_back(edge_origin[e]);
  }
  for (size_t c = 0; c < observed.circles.size(); ++c) {
    if (explained(edge_count + c)) continue;
    residual.circles.push_back(observed.circles[c]);
    new_circle_origin.push_back(circle_origin[c]);
  }
  edge_origin = std::move(new_edge_origin);
  circle_origin = std::move(new_circle_origin);
  return residual;
}

}  // namespace

MatcherResult WireframeMatcher::Match(const ObservedWireframe& observed,
                                      const std::optional<TablePlane>& table_in_cam,
                                      const Eigen::Vector3d& viewpoint_in_cam) const {
  const Clock::time_point start = Clock::now();
  MatcherResult result;
  MatcherStats& stats = result.stats;

  // Passes on what the accepted hypotheses leave unexplained (options.max_passes).
  std::vector<Candidate> accepted;
  ObservedWireframe remaining = observed;
  std::vector<int> edge_origin(observed.edges.size());
  std::vector<int> circle_origin(observed.circles.size());
  std::iota(edge_origin.begin(), edge_origin.end(), 0);
  std::iota(circle_origin.begin(), circle_origin.end(), 0);
  for (int pass = 0; pass < options_.max_passes; ++pass) {
    if (remaining.edges.empty() && remaining.circles.empty()) break;
    ++stats.passes;
    std::vector<Candidate> found =
        RunPass(options_, models_, stable_poses_, remaining, table_in_cam, viewpoint_in_cam, stats);
    if (found.empty()) break;
    remaining = Unexplained(remaining, found, edge_origin, circle_origin);
    for (Candidate& c : found) accepted.push_back(std::move(c));
  }

  // The accepted hypotheses of all passes scored against the whole observation, so that the
  // rigidity check compares like with like.
  const PreparedObservation observation = PrepareObservation(options_, observed, viewpoint_in_cam);
  if (stats.passes > 1) {
    ForEachHypothesis(options_.num_threads, accepted.size(), [&](size_t i) {
      Candidate& c = accepted[i];
      c.match = TestHypothesis(options_,
                               observation,
                               models_[c.hypothesis.model],
                               c.hypothesis.cam_from_part,
                               table_in_cam);
    });
    stats.tests += static_cast<int>(accepted.size());
  }

  const Clock::time_point stage = Clock::now();
  const Removal removal(options_, models_, observation, table_in_cam.has_value(), stats);
  // Negative evidence, and the final table limit, before rigidity, so that a wrong part does not
  // push out a right one.
  // The two checks in the order of Removal::Run (silhouette first); the limb coverage is
  // computed once, for the check or the debug log.
  for (Candidate& c : accepted) {
    if (!c.alive) continue;
    const MatcherModel& model = models_[c.hypothesis.model];
    const VisibleCoverage coverage =
        ComputeVisibleCoverage(options_, observation, model, c.hypothesis.cam_from_part);
    std::optional<VisibleCoverage> limb_coverage;
    if (options_.debug || SilhouetteOnly(options_, c.match))
      limb_coverage = ComputeLimbCoverage(options_, observation, model, c.hypothesis.cam_from_part);
    if (options_.debug) {
      std::ostringstream text;
      text << coverage << " outline " << *limb_coverage << "; " << c.match;
      spdlog::info(
          "matcher: accepted '{}' support {} mm: {}", model.name, c.match.support_mm, text.str());
    }
    if (PoorSilhouetteOnly(
            options_, observation, model, c.hypothesis.cam_from_part, c.match, limb_coverage)) {
      c.alive = false;
      ++stats.rejected_silhouette;
    } else if (options_.reject_ambiguous && c.ambiguous) {
      c.alive = false;
      ++stats.rejected_ambiguous;
    } else if (coverage.Fraction() < options_.min_visible_coverage) {
      c.alive = false;
      ++stats.rejected_coverage;
    } else if (table_in_cam) {
      RejectOffTheTable(options_, observation, models_, stable_poses_, *table_in_cam, c, stats);
    }
  }
  removal.Rigidity(accepted);
  if (options_.second_best_check) removal.SecondBest(accepted);
  stats.removal_s += SecondsSince(stage);

  for (const Candidate& c : accepted) {
    if (!c.alive) continue;
    const MatcherModel& model = models_[c.hypothesis.model];
    MatchedPart part{c.hypothesis.model,
                     model.obj_id,
                     model.name,
                     c.hypothesis.cam_from_part,
                     c.match.support_mm / model.length_mm,
                     c.match.support_mm,
                     c.hypothesis.rotation_unresolved};
    if (table_in_cam) {
      if (const auto resting = RestOnTable(
              options_, observation, model, stable_poses_[c.hypothesis.model], *table_in_cam, c)) {
        part.cam_from_part = resting->cam_from_part;
        part.stable_pose = resting->stable_pose;
        part.support_mm = resting->support_mm;
        part.score = resting->support_mm / model.length_mm;
        ++stats.rested_on_table;
      }
    }
    result.parts.push_back(part);
  }
  std::stable_sort(
      result.parts.begin(), result.parts.end(), [](const MatchedPart& a, const MatchedPart& b) {
        return a.support_mm > b.support_mm;
      });
  stats.accepted = static_cast<int>(result.parts.size());
  stats.total_s = SecondsSince(start);
  if (options_.debug) {
    std::ostringstream text;
    text << stats;
    spdlog::info("matcher: {} observed edges, {} circles; {}",
                 observed.edges.size(),
                 observed.circles.size(),
                 text.str());
  }
  return result;
}

TablePlane TableInCamera(const Eigen::Isometry3d& cam_from_world) {
  const Eigen::Vector3d normal = cam_from_world.linear() * Eigen::Vector3d::UnitZ();
  return TablePlane(normal, cam_from_world.translation());
}

std::ostream& operator<<(std::ostream& os, const MatchedPart& part) {
  const Eigen::AngleAxisd rotation(part.cam_from_part.linear());
  return os << "MatchedPart{model " << part.model << " '" << part.name << "' obj " << part.obj_id
            << ", t=(" << part.cam_from_part.translation().transpose()
            << ") mm, R=" << rotation.angle() << " rad about (" << rotation.axis().transpose()
            << "), score " << part.score << ", support " << part.support_mm << " mm"
            << (part.rotation_unresolved ? ", unresolved" : "")
            << (part.stable_pose >= 0 ? ", on the table" : "") << "}";
}

std::ostream& operator<<(std::ostream& os, const MatcherStats& stats) {
  return os << "MatcherStats{" << stats.generation << ", passes " << stats.passes << ", hypotheses "
            << stats.hypotheses << ", tests " << stats.tests << ", rejected: support "
            << stats.rejected_support << ", table " << stats.rejected_table << ", conflict "
            << stats.rejected_conflict << ", refinement " << stats.rejected_refinement
            << ", rigidity " << stats.rejected_rigidity << ", second best "
            << stats.rejected_second_best << ", coverage " << stats.rejected_coverage
            << ", silhouette only " << stats.rejected_silhouette << ", sunk " << stats.rejected_sunk
            << ", floating " << stats.rejected_floating << ", ambiguous "
            << stats.rejected_ambiguous << ", merged single-limb " << stats.merged_single_limb
            << "; accepted " << stats.accepted << " (" << stats.rested_on_table
            << " put on the table); times generation " << stats.generation_s << " s, testing "
            << stats.testing_s << " s, refinement " << stats.refinement_s << " s, removal "
            << stats.removal_s << " s, total " << stats.total_s << " s}";
}

}  // namespace palletlab::recog
