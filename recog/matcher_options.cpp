#include "recog/matcher_options.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace palletlab::recog {
namespace {

void Require(bool ok, const char* field, const char* rule, double value) {
  if (!ok) {
    throw std::invalid_argument(std::string("MatcherOptions.") + field + " must be " + rule +
                                ", got " + std::to_string(value));
  }
}

}  // namespace

void MatcherOptions::Check() const {
  table_snap.Check();
  Require(scale_mm > 0.0, "scale_mm", "> 0", scale_mm);
  Require(use_s1 || use_s2 || use_s3 || use_s4 || use_s5,
          "use_s1/use_s2/use_s3/use_s4/use_s5",
          "true for at least one",
          0);
  Require(max_relative_length_difference >= 0.0 && max_relative_length_difference < 1.0,
          "max_relative_length_difference",
          "in [0, 1)",
          max_relative_length_difference);
  Require(max_cosine_difference >= 0.0 && max_cosine_difference <= 2.0,
          "max_cosine_difference",
          "in [0, 2]",
          max_cosine_difference);
  Require(s4_max_axis_angle_rad >= 0.0 && s4_max_axis_angle_rad < 1.5708,
          "s4_max_axis_angle_rad",
          "in [0, pi / 2)",
          s4_max_axis_angle_rad);
  Require(silhouette_max_angle_rad >= 0.0 && silhouette_max_angle_rad < 1.5708,
          "silhouette_max_angle_rad",
          "in [0, pi / 2)",
          silhouette_max_angle_rad);
  Require(single_limb_max_tilt_rad >= 0.0 && single_limb_max_tilt_rad < 1.5708,
          "single_limb_max_tilt_rad",
          "in [0, pi / 2)",
          single_limb_max_tilt_rad);
  Require(single_limb_max_depth_offset_mm >= 0.0,
          "single_limb_max_depth_offset_mm",
          ">= 0",
          single_limb_max_depth_offset_mm);
  Require(single_limb_min_length_fraction >= 0.0 && single_limb_min_length_fraction <= 1.0,
          "single_limb_min_length_fraction",
          "in [0, 1]",
          single_limb_min_length_fraction);
  Require(max_start_features >= 1, "max_start_features", ">= 1", max_start_features);
  Require(used_start_features >= 1, "used_start_features", ">= 1", used_start_features);
  Require(max_feature_pairs_per_model >= 1,
          "max_feature_pairs_per_model",
          ">= 1",
          max_feature_pairs_per_model);
  Require(lower_end_point_limit >= 0.0 && lower_end_point_limit < 1.0,
          "lower_end_point_limit",
          "in [0, 1)",
          lower_end_point_limit);
  Require(upper_end_point_limit > 1.0 - lower_end_point_limit && upper_end_point_limit <= 2.0,
          "upper_end_point_limit",
          "in (1 - lower_end_point_limit, 2]",
          upper_end_point_limit);
  Require(max_radius_ratio >= 1.0, "max_radius_ratio", ">= 1", max_radius_ratio);
  Require(circle_segments >= 8 && circle_segments <= 1000,
          "circle_segments",
          "in [8, 1000]",
          circle_segments);
  Require(unresolved_rotation_steps >= 0 && unresolved_rotation_steps <= 3600,
          "unresolved_rotation_steps",
          "in [0, 3600]",
          unresolved_rotation_steps);
  Require(min_support_fraction >= 0.0 && min_support_fraction <= 1.0,
          "min_support_fraction",
          "in [0, 1]",
          min_support_fraction);
  Require(max_overlap_fraction >= 0.0 && max_overlap_fraction <= 1.0,
          "max_overlap_fraction",
          "in [0, 1]",
          max_overlap_fraction);
  Require(close_support_fraction >= 0.0 && close_support_fraction < 1.0,
          "close_support_fraction",
          "in [0, 1)",
          close_support_fraction);
  Require(table_below_factor >= 0.0, "table_below_factor", ">= 0", table_below_factor);
  Require(final_table_below_factor >= 0.0 && std::isfinite(final_table_below_factor),
          "final_table_below_factor",
          ">= 0 and finite",
          final_table_below_factor);
  Require(table_above_factor >= 0.0, "table_above_factor", ">= 0", table_above_factor);
  Require(table_weight_below >= 0.0, "table_weight_below", ">= 0", table_weight_below);
  Require(table_weight_above >= 0.0, "table_weight_above", ">= 0", table_weight_above);
  Require(refinement_rounds >= 0 && refinement_rounds <= 100,
          "refinement_rounds",
          "in [0, 100]",
          refinement_rounds);
  Require(
      vertex_pair_distance_mm >= 0.0, "vertex_pair_distance_mm", ">= 0", vertex_pair_distance_mm);
  Require(max_start_features_outside_table >= 0 && max_start_features_outside_table <= 1000,
          "max_start_features_outside_table",
          "in [0, 1000]",
          max_start_features_outside_table);
  Require(max_passes >= 1 && max_passes <= 100, "max_passes", "in [1, 100]", max_passes);
  Require(symmetry_max_translation_mm >= 0.0,
          "symmetry_max_translation_mm",
          ">= 0",
          symmetry_max_translation_mm);
  Require(symmetry_max_angle_rad >= 0.0 && symmetry_max_angle_rad <= 3.15,
          "symmetry_max_angle_rad",
          "in [0, pi]",
          symmetry_max_angle_rad);
  Require(second_best_margin >= 0.0 && second_best_margin < 1.0,
          "second_best_margin",
          "in [0, 1)",
          second_best_margin);
  Require(min_visible_coverage >= 0.0 && min_visible_coverage <= 1.0,
          "min_visible_coverage",
          "in [0, 1]",
          min_visible_coverage);
  Require(silhouette_only_fraction > 0.0 && silhouette_only_fraction <= 1.0,
          "silhouette_only_fraction",
          "in (0, 1]",
          silhouette_only_fraction);
  Require(min_silhouette_coverage >= 0.0 && min_silhouette_coverage <= 1.0,
          "min_silhouette_coverage",
          "in [0, 1]",
          min_silhouette_coverage);
  Require(max_silhouette_only_float_r >= 0.0 && std::isfinite(max_silhouette_only_float_r),
          "max_silhouette_only_float_r",
          ">= 0 and finite",
          max_silhouette_only_float_r);
  Require(max_float_r >= 0.0 && std::isfinite(max_float_r),
          "max_float_r",
          ">= 0 and finite",
          max_float_r);
  Require(floating_limb_fraction > 0.0 && floating_limb_fraction <= 1.0,
          "floating_limb_fraction",
          "in (0, 1]",
          floating_limb_fraction);
  Require(min_distinctive_observed_r >= 0.0 && std::isfinite(min_distinctive_observed_r),
          "min_distinctive_observed_r",
          ">= 0 and finite",
          min_distinctive_observed_r);
  Require(min_distinctive_evidence_fraction >= 0.0 && min_distinctive_evidence_fraction <= 1.0,
          "min_distinctive_evidence_fraction",
          "in [0, 1]",
          min_distinctive_evidence_fraction);
  Require(num_threads >= 0, "num_threads", ">= 0", num_threads);
}

std::ostream& operator<<(std::ostream& os, const MatcherOptions& options) {
  return os << "MatcherOptions{r=" << options.scale_mm << " mm, s1=" << options.use_s1
            << ", s2=" << options.use_s2 << ", s3=" << options.use_s3 << ", s4=" << options.use_s4
            << " (axis within " << options.s4_max_axis_angle_rad << " rad), s5=" << options.use_s5
            << ", dl=" << options.max_relative_length_difference
            << ", da=" << options.max_cosine_difference << ", start " << options.max_start_features
            << "/" << options.used_start_features << ", pairs "
            << options.max_feature_pairs_per_model << ", ends [" << -options.lower_end_point_limit
            << ", " << options.upper_end_point_limit << "], zeta=" << options.max_radius_ratio
            << ", d1=" << options.min_support_fraction << ", d2=" << options.max_overlap_fraction
            << ", d3=" << options.close_support_fraction << ", table ["
            << -options.table_below_factor << ", " << options.table_above_factor << "] r"
            << (options.table_limits_in_generation ? " (in generation, passing over " : "")
            << (options.table_limits_in_generation
                    ? std::to_string(options.max_start_features_outside_table) + " start features)"
                    : "")
            << ", final below " << options.final_table_below_factor << " r"
            << ", alpha=" << options.table_weight_below << ", beta=" << options.table_weight_above
            << ", rounds=" << options.refinement_rounds << ", symmetries=" << options.use_symmetries
            << ", second_best=" << options.second_best_check << " (margin "
            << options.second_best_margin << ")"
            << ", coverage=" << options.min_visible_coverage
            << ", edges_on_circles=" << options.edges_on_circles << ", silhouette-only "
            << options.silhouette_only_fraction << " needs coverage "
            << options.min_silhouette_coverage << " and rests within "
            << options.max_silhouette_only_float_r << " r (at a limb fraction of "
            << options.floating_limb_fraction << "), any part within " << options.max_float_r
            << " r (also in refinement: " << options.rest_checks_in_refinement << ")"
            << ", reject_ambiguous=" << options.reject_ambiguous << " (distinctive "
            << options.min_distinctive_observed_r
            << " r), distinctive_evidence_decides=" << options.distinctive_evidence_decides
            << " (fraction " << options.min_distinctive_evidence_fraction << "), "
            << options.table_snap << ", threads=" << options.num_threads << "}";
}

}  // namespace palletlab::recog
