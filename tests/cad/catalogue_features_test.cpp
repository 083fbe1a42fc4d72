// The join of the part catalogue with wireframe extraction, symmetry search and stable poses (the
// cad issue's acceptance criteria): on every catalogue part, extraction from its own mesh recovers
// the exact features and the exact symmetry group, every stable pose is verified, and a real mesh
// (2CylinderEngine, assimp-testmodels) gives a usable model.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "cad/feature_extraction.h"
#include "cad/mesh_import.h"
#include "cad/part_catalogue.h"
#include "cad/stable_poses.h"
#include "cad/symmetry_search.h"
#include "tests/testing/solid_checks.h"

namespace palletlab::cad {
namespace {

// The tolerance for a recovered feature, mm.
constexpr double kFeatureToleranceMm = 0.05;

struct PartAndFeatures {
  Part part;
  FeatureExtractionResult extracted;
};

class CatalogueFeaturesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    parts_ = new std::vector<PartAndFeatures>;
    for (Part& part : BuildCatalogue(CatalogueOptions{})) {
      FeatureExtractionResult extracted = ExtractWireframe(FeatureExtractionOptions{}, part.mesh);
      parts_->push_back({std::move(part), std::move(extracted)});
    }
  }
  static void TearDownTestSuite() {
    delete parts_;
    parts_ = nullptr;
  }
  static std::vector<PartAndFeatures>* parts_;
};
std::vector<PartAndFeatures>* CatalogueFeaturesTest::parts_ = nullptr;

// Distance between the lines ab and cd: the larger end-point distance, in the better of the two
// orientations, mm.
double LineDistance(const Eigen::Vector3d& a,
                    const Eigen::Vector3d& b,
                    const Eigen::Vector3d& c,
                    const Eigen::Vector3d& d) {
  return std::min(std::max((a - c).norm(), (b - d).norm()),
                  std::max((a - d).norm(), (b - c).norm()));
}

// Distance between two circles: the largest of the centre distance, the radius difference and
// the rim displacement by the angle between the normals (sine × radius), mm.
double CircleDistance(const Circle3d& a, const Circle3d& b) {
  const double sine = a.normal.normalized().cross(b.normal.normalized()).norm();
  return std::max({(a.centre_mm - b.centre_mm).norm(),
                   std::abs(a.radius_mm - b.radius_mm),
                   sine * std::max(a.radius_mm, b.radius_mm)});
}

std::string LineText(const WireframeModel& model, const WireframeEdge& e) {
  std::ostringstream os;
  os << "line (" << model.vertices_mm[e.start].transpose() << ") - ("
     << model.vertices_mm[e.end].transpose() << ")";
  return os.str();
}

std::string CircleText(const Circle3d& c) {
  std::ostringstream os;
  os << "circle centre (" << c.centre_mm.transpose() << ") normal (" << c.normal.transpose()
     << ") r " << c.radius_mm;
  return os.str();
}

// One-to-one matching of the exact non-seam features with the extracted ones; returns a readable
// list of what is missing and what is extra (empty when both models agree), and the largest
// distance of a matched pair in `worst_mm`.
std::string FeatureMismatches(const std::string& name,
                              const WireframeModel& exact,
                              const WireframeModel& extracted,
                              double& worst_mm) {
  worst_mm = 0.0;
  std::ostringstream report;
  std::vector<bool> line_used(extracted.edges.size(), false);
  for (const WireframeEdge& e : exact.edges) {
    if (e.seam) continue;
    bool found = false;
    for (size_t j = 0; j < extracted.edges.size() && !found; ++j) {
      const WireframeEdge& f = extracted.edges[j];
      const double distance_mm = LineDistance(exact.vertices_mm[e.start],
                                              exact.vertices_mm[e.end],
                                              extracted.vertices_mm[f.start],
                                              extracted.vertices_mm[f.end]);
      if (line_used[j] || distance_mm > kFeatureToleranceMm) continue;
      found = line_used[j] = true;
      worst_mm = std::max(worst_mm, distance_mm);
    }
    if (!found) report << name << ": missing exact " << LineText(exact, e) << "\n";
  }
  std::vector<bool> circle_used(extracted.circles.size(), false);
  for (const Circle3d& c : exact.circles) {
    bool found = false;
    for (size_t j = 0; j < extracted.circles.size() && !found; ++j) {
      const double distance_mm = CircleDistance(c, extracted.circles[j]);
      if (circle_used[j] || distance_mm > kFeatureToleranceMm) continue;
      found = circle_used[j] = true;
      worst_mm = std::max(worst_mm, distance_mm);
    }
    if (!found) report << name << ": missing exact " << CircleText(c) << "\n";
  }
  for (size_t j = 0; j < extracted.edges.size(); ++j) {
    if (extracted.edges[j].seam) report << name << ": extraction produced a seam\n";
    if (!line_used[j]) {
      report << name << ": extra extracted " << LineText(extracted, extracted.edges[j]) << "\n";
    }
  }
  for (size_t j = 0; j < extracted.circles.size(); ++j) {
    if (!circle_used[j]) {
      report << name << ": extra extracted " << CircleText(extracted.circles[j]) << "\n";
    }
  }
  return report.str();
}

int NonSeamLines(const WireframeModel& model) {
  return static_cast<int>(std::count_if(
      model.edges.begin(), model.edges.end(), [](const WireframeEdge& e) { return !e.seam; }));
}

TEST_F(CatalogueFeaturesTest, ExtractionFromTheMeshRecoversTheExactFeatures) {
  std::ostringstream table;
  table << "part             lines exact/extracted  circles exact/extracted  worst mm\n";
  for (const PartAndFeatures& p : *parts_) {
    const WireframeModel& exact = p.part.wireframe;
    const WireframeModel& extracted = p.extracted.model;
    double worst_mm = 0.0;
    const std::string mismatches = FeatureMismatches(p.part.name, exact, extracted, worst_mm);
    table << std::left << std::setw(17) << p.part.name << std::setw(6) << NonSeamLines(exact)
          << std::setw(17) << p.extracted.lines << std::setw(6) << exact.circles.size()
          << std::setw(19) << p.extracted.circles << worst_mm << "\n";
    EXPECT_EQ(p.extracted.lines, static_cast<int>(extracted.edges.size())) << p.part.name;
    EXPECT_EQ(p.extracted.circles, static_cast<int>(extracted.circles.size())) << p.part.name;
    EXPECT_TRUE(mismatches.empty()) << mismatches;
  }
  std::cout << table.str();
}

TEST_F(CatalogueFeaturesTest, SymmetrySearchFindsTheExactGroupFromExtractedAndExactFeatures) {
  // Extracted features lie on the exact ones to far better than the search's 0.05 mm, so the
  // found symmetries agree with the catalogue's to 1e-4 rad and 1e-3 mm.
  constexpr double kMaxAngleRad = 1e-4;
  constexpr double kMaxDistanceMm = 1e-3;
  std::ostringstream table;
  table << "part             order exact/extracted/exact-model  continuous\n";
  for (const PartAndFeatures& p : *parts_) {
    const SymmetryGroup& exact = p.part.wireframe.symmetries;
    const SymmetryGroup from_extracted = FindSymmetries({}, p.extracted.model);
    // FindSymmetries ignores seams, so the exact model gives the physical group too.
    const SymmetryGroup from_exact = FindSymmetries({}, p.part.wireframe);
    table << std::left << std::setw(17) << p.part.name << std::setw(6) << exact.discrete.size()
          << std::setw(6) << from_extracted.discrete.size() << std::setw(24)
          << from_exact.discrete.size() << exact.continuous.size() << "\n";
    EXPECT_TRUE(AreEquivalent(from_extracted, exact, kMaxAngleRad, kMaxDistanceMm))
        << p.part.name << ": from extracted features " << from_extracted << "\nexact " << exact;
    EXPECT_TRUE(AreEquivalent(from_exact, exact, kMaxAngleRad, kMaxDistanceMm))
        << p.part.name << ": from exact features " << from_exact << "\nexact " << exact;
  }
  std::cout << table.str();
}

// Every triangle with its own three vertices, as many mesh files store them.
TriangleMesh Soup(const TriangleMesh& mesh) {
  TriangleMesh soup;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const int first = static_cast<int>(soup.vertices_mm.size());
    for (int k = 0; k < 3; ++k) soup.vertices_mm.push_back(mesh.vertices_mm[t(k)]);
    soup.triangles.emplace_back(first, first + 1, first + 2);
  }
  return soup;
}

TEST(CatalogueFeatures, CoarsestTessellationAsATriangleSoupInAGeneralPoseGivesTheSameFeatures) {
  // The coarsest sagitta the catalogue accepts (fewest segments per circle), no seams, the mesh as
  // an unshared triangle soup in a general pose: the exact features, moved, are still recovered.
  Eigen::Isometry3d moved_from_part = Eigen::Isometry3d::Identity();
  moved_from_part.linear() =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, -2.0, 0.5).normalized()).toRotationMatrix();
  moved_from_part.translation() = Eigen::Vector3d(120.0, -35.0, 410.0);
  for (const Part& part : BuildCatalogue({.max_sagitta_mm = 1.0, .seams = false})) {
    const FeatureExtractionResult extracted =
        ExtractWireframe({}, Soup(Transformed(part.mesh, moved_from_part)));
    double worst_mm = 0.0;
    const std::string mismatches = FeatureMismatches(
        part.name, Transformed(part.wireframe, moved_from_part), extracted.model, worst_mm);
    EXPECT_TRUE(mismatches.empty()) << mismatches;
    EXPECT_LE(worst_mm, 1e-6) << part.name;
    // The group found in the moved frame is the catalogue's, conjugated by the motion.
    EXPECT_TRUE(AreEquivalent(FindSymmetries({}, extracted.model),
                              Transformed(part.wireframe, moved_from_part).symmetries,
                              1e-4,
                              1e-3))
        << part.name;
  }
}

// The rotations among the test candidates (cube group, multiples of 30° about z with and without
// the flip, the L's bisector flip) that map the mesh onto itself: symmetric faces of the hull
// must have equal probabilities.
std::vector<Eigen::Isometry3d> MeshSymmetries(const TriangleMesh& mesh) {
  std::vector<Eigen::Isometry3d> out;
  for (const Eigen::Isometry3d& r : testing::CandidateRotations()) {
    // The candidate lists overlap (the identity, the half turns about the axes): each once.
    if (std::any_of(out.begin(), out.end(), [&](const Eigen::Isometry3d& s) {
          return testing::SameIsometry(r, s, 1e-12);
        })) {
      continue;
    }
    if (testing::MapsVerticesOntoThemselves(mesh, r, 1e-9)) out.push_back(r);
  }
  return out;
}

TEST_F(CatalogueFeaturesTest, StablePosesAreVerifiedAndSymmetricFacesEquallyLikely) {
  constexpr double kProbabilityTolerance = 1e-9;
  constexpr double kNormalTolerance = 1e-9;
  std::ostringstream table;
  for (const PartAndFeatures& p : *parts_) {
    const TriangleMesh& mesh = p.part.mesh;
    const std::vector<StablePose> poses = ComputeStablePoses({}, mesh);
    ASSERT_FALSE(poses.empty()) << p.part.name;
    double total = 0.0;
    for (const StablePose& pose : poses) {
      total += pose.probability;
      const StablePoseVerification check = VerifyStablePose(mesh, pose, 1e-6);
      EXPECT_TRUE(check.valid) << p.part.name << " " << pose << " " << check;
      EXPECT_LE(std::abs(check.min_vertex_z_mm), 1e-6) << p.part.name << " " << pose;
      EXPECT_GE(pose.contact_polygon_mm.size(), 3u) << p.part.name << " " << pose;
      EXPECT_GT(pose.probability, 0.0) << p.part.name;
    }
    EXPECT_NEAR(total, 1.0, 1e-9) << p.part.name;

    // A symmetry of the mesh maps a resting face onto a resting face of the same probability.
    const std::vector<Eigen::Isometry3d> symmetries = MeshSymmetries(mesh);
    EXPECT_GE(symmetries.size(), p.part.wireframe.symmetries.discrete.size()) << p.part.name;
    for (const StablePose& pose : poses) {
      for (const Eigen::Isometry3d& s : symmetries) {
        const Eigen::Vector3d normal = s.linear() * pose.face_normal_in_part;
        const auto image = std::find_if(poses.begin(), poses.end(), [&](const StablePose& q) {
          return (q.face_normal_in_part - normal).norm() <= kNormalTolerance;
        });
        if (image == poses.end()) {
          ADD_FAILURE() << p.part.name << ": the symmetric image of " << pose << " is no pose\n"
                        << s.matrix();
          continue;
        }
        EXPECT_NEAR(image->probability, pose.probability, kProbabilityTolerance)
            << p.part.name << " " << pose << " vs " << *image;
      }
    }

    // The table: poses of equal probability (symmetric faces) on one line.
    table << p.part.name << ": " << poses.size() << " poses, " << symmetries.size()
          << " mesh symmetries\n";
    for (size_t i = 0; i < poses.size();) {
      size_t j = i;
      while (j < poses.size() &&
             std::abs(poses[j].probability - poses[i].probability) <= kProbabilityTolerance) {
        ++j;
      }
      table << "  " << (j - i) << " x p=" << std::fixed << std::setprecision(5)
            << poses[i].probability << std::defaultfloat << "  e.g. normal ("
            << poses[i].face_normal_in_part.transpose() << "), com height "
            << poses[i].com_height_mm << " mm, " << poses[i].contact_polygon_mm.size()
            << " contact corners\n";
      i = j;
    }
  }
  std::cout << table.str();
}

const std::filesystem::path kEngineFile =
    "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb";

TEST(CatalogueFeaturesEngine, TwoCylinderEngineGivesAUsableModel) {
  if (!std::filesystem::exists(kEngineFile)) GTEST_SKIP() << "assimp-testmodels not installed";
  // The model's numbers are millimetres although glTF means metres. The file is +y up (glTF), so
  // the import turns it to +z up: file (x, y, z) → (x, -z, y).
  const MeshImportResult imported = ImportMesh({.units = LengthUnit::kMillimetre}, kEngineFile);
  // A real mesh: vertices repeated per primitive are welded at 1 µm (float coordinates of a
  // ~750 mm model carry ~4e-5 mm of rounding), everything else as for the catalogue.
  const FeatureExtractionOptions options{.vertex_merge_tolerance_mm = 1e-3};
  const FeatureExtractionResult result = ExtractWireframe(options, imported.mesh);
  std::cout << "2CylinderEngine: " << imported.mesh.triangles.size() << " triangles, "
            << result.crease_edges << " crease edges, " << result.chains << " chains -> "
            << result.lines << " lines, " << result.circles << " circles (" << result.arcs_dropped
            << " arcs dropped, " << result.polyline_runs_removed << " polyline runs and "
            << result.short_features_removed << " short features removed)\n";
  // Measured: 4482 lines, 658 circles; the bounds leave about 20 % either way.
  EXPECT_GT(result.lines, 3500);
  EXPECT_LT(result.lines, 5500);
  EXPECT_GT(result.circles, 520);
  EXPECT_LT(result.circles, 800);

  // The cooling fins of the two cylinders: circles of r 58.42 mm on the cylinder axes, along x at
  // y = ±20 mm, z = 0 (file z = ∓20). Measured: 22 fin circles on each axis.
  for (const double y_mm : {-20.0, 20.0}) {
    int fins = 0;
    for (const Circle3d& c : result.model.circles) {
      if (std::abs(c.radius_mm - 58.42) <= 0.1 && std::abs(c.normal.normalized().x()) >= 1 - 1e-6 &&
          std::hypot(c.centre_mm.y() - y_mm, c.centre_mm.z()) <= 0.1) {
        ++fins;
      }
    }
    std::cout << "  fin circles (r 58.42) on the axis y = " << y_mm << " mm: " << fins << "\n";
    EXPECT_GE(fins, 20) << "axis y = " << y_mm << " mm";
  }
}

}  // namespace
}  // namespace palletlab::cad
