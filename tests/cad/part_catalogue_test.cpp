#include "cad/part_catalogue.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <stdexcept>

#include "cad/tessellation.h"
#include "tests/testing/eigen_matchers.h"
#include "tests/testing/solid_checks.h"

namespace palletlab::cad {
namespace {

using testing::IsNear;
constexpr double kPi = std::numbers::pi;
constexpr double kCreaseRad = 30.0 * kPi / 180.0;

// What each part must be, derived from its drawing (dimensions in the comments of
// cad/part_catalogue.cpp), not from the code that builds it.
struct Expected {
  double volume_mm3;
  int lines;  // non-seam straight edges; -1: not counted by hand
  int circles;
  int seams;
  int discrete_order;
  int continuous;
  MaterialClass material;
};

const std::map<std::string, Expected>& ExpectedParts() {
  const double cube = 28.5 * 28.5 * 28.5;
  static const std::map<std::string, Expected> parts = {
      {"small_block", {30.0 * 20 * 15, 12, 0, 0, 4, 0, MaterialClass::kSteel}},
      {"stepped_block", {(60.0 * 15 + 30 * 15) * 40, 18, 0, 0, 1, 0, MaterialClass::kSteel}},
      {"l_bracket", {(50.0 * 8 + 8 * 42) * 40, 18, 0, 0, 2, 0, MaterialClass::kAluminium}},
      {"dovetail_block",
       {(60.0 * 30 - 0.5 * (20 + 30) * 12) * 40, 24, 0, 0, 2, 0, MaterialClass::kSteel}},
      {"slotted_block", {(70.0 * 25 - 16 * 10) * 40, 24, 0, 0, 2, 0, MaterialClass::kAluminium}},
      {"hex_prism_bore",
       {(1.5 * std::sqrt(3.0) * 400 - kPi * 64) * 25, 18, 2, 0, 12, 0, MaterialClass::kBrass}},
      // Ø10 × 38 cylinder and two 1 mm chamfer frustums (r 4 → 5).
      {"pin",
       {kPi * (25.0 * 38 + 2.0 / 3.0 * (16 + 20 + 25)), 0, 4, 3, 2, 1, MaterialClass::kSteel}},
      {"sleeve", {kPi * (400.0 * 50 - 144 * 44), 0, 4, 2, 1, 1, MaterialClass::kAluminium}},
      {"stepped_pin", {kPi * (100.0 * 25 + 36 * 30), 0, 4, 2, 1, 1, MaterialClass::kSteel}},
      {"long_shaft", {kPi * 36.0 * 140, 0, 2, 1, 2, 1, MaterialClass::kSteel}},
      {"flange", {kPi * (1600.0 - 225 - 6 * 16) * 12, 0, 16, 0, 12, 0, MaterialClass::kSteel}},
      {"spool",
       {kPi * (2 * 400.0 * 6 + 11.8 * 11.8 * 38), 0, 8, 4, 1, 1, MaterialClass::kAluminium}},
      {"glass_tube",
       {kPi * ((225.0 - 169) * 100 + 2 * (324.0 - 225) * 5),
        0,
        12,
        6,
        2,
        1,
        MaterialClass::kGlass}},
      // Soma pieces: V, L are L-shaped hexagonal prisms, T and Z octagonal prisms.
      {"soma_v", {3 * cube, 18, 0, 0, 2, 0, MaterialClass::kWood}},
      {"soma_l", {4 * cube, 18, 0, 0, 1, 0, MaterialClass::kWood}},
      {"soma_t", {4 * cube, 24, 0, 0, 2, 0, MaterialClass::kWood}},
      {"soma_z", {4 * cube, 24, 0, 0, 2, 0, MaterialClass::kWood}},
      {"soma_a", {4 * cube, -1, 0, 0, 2, 0, MaterialClass::kWood}},
      {"soma_b", {4 * cube, -1, 0, 0, 2, 0, MaterialClass::kWood}},
      {"soma_p", {4 * cube, -1, 0, 0, 3, 0, MaterialClass::kWood}},
  };
  return parts;
}

int CountEdges(const WireframeModel& wire, bool seam) {
  return static_cast<int>(std::count_if(wire.edges.begin(),
                                        wire.edges.end(),
                                        [&](const WireframeEdge& e) { return e.seam == seam; }));
}

class CatalogueTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    parts_ = new std::vector<Part>(BuildCatalogue(CatalogueOptions{}));
  }
  static void TearDownTestSuite() {
    delete parts_;
    parts_ = nullptr;
  }
  static std::vector<Part>* parts_;
};
std::vector<Part>* CatalogueTest::parts_ = nullptr;

TEST_F(CatalogueTest, HasTheThirteenDiacPartsAndSevenSomaPiecesWithStableIds) {
  ASSERT_EQ(parts_->size(), 20u);
  const std::vector<std::string> names = CatalogueNames();
  ASSERT_EQ(names.size(), parts_->size());
  std::set<std::string> unique_names;
  for (size_t i = 0; i < parts_->size(); ++i) {
    const Part& part = (*parts_)[i];
    EXPECT_EQ(part.obj_id, static_cast<int>(i) + 1);
    EXPECT_EQ(part.name, names[i]);
    EXPECT_TRUE(unique_names.insert(part.name).second) << part.name;
    EXPECT_TRUE(ExpectedParts().contains(part.name)) << part.name;
    EXPECT_TRUE(IsCataloguePart(part.name));
  }
  EXPECT_EQ(unique_names.size(), ExpectedParts().size());
  EXPECT_FALSE(IsCataloguePart("flangee"));
  EXPECT_FALSE(IsCataloguePart(""));
  EXPECT_EQ(
      UnknownCataloguePartMessage("x").rfind("unknown catalogue part 'x' (known: small_block, "
                                             "stepped_block, ",
                                             0),
      0u);
}

TEST_F(CatalogueTest, MeshesAreClosedWithAnalyticVolumesAndSizesOfOneToFifteenCentimetres) {
  const CatalogueOptions options;
  for (const Part& part : *parts_) {
    SCOPED_TRACE(part.name);
    const Expected& expected = ExpectedParts().at(part.name);
    EXPECT_TRUE(IsClosedManifold(part.mesh));
    // An inscribed tessellation is off by at most its curved area times the sagitta; the surface
    // area bounds the curved area.
    EXPECT_NEAR(
        Volume(part.mesh), expected.volume_mm3, SurfaceArea(part.mesh) * options.max_sagitta_mm);
    const AxisAlignedBox box = BoundingBox(part.mesh);
    EXPECT_THAT(Eigen::Vector3d(box.min_mm + box.max_mm), IsNear(Eigen::Vector3d::Zero(), 1e-9));
    EXPECT_GE(box.Size().minCoeff(), 10.0 - 1e-9);
    EXPECT_LE(box.Size().maxCoeff(), 150.0 + 1e-9);
    EXPECT_EQ(part.material, expected.material);
    // Centre of mass inside the box and fixed by every symmetry.
    const Eigen::Vector3d com = CentreOfMass(part.mesh);
    EXPECT_TRUE((com.array() > box.min_mm.array()).all() &&
                (com.array() < box.max_mm.array()).all())
        << com.transpose();
    for (const Eigen::Isometry3d& s : part.wireframe.symmetries.discrete) {
      EXPECT_THAT(Eigen::Vector3d(s * com), IsNear(com, 1e-9));
    }
    for (const ContinuousSymmetry& c : part.wireframe.symmetries.continuous) {
      EXPECT_LE((com - c.offset_mm).cross(c.axis).norm(), 1e-9);
    }
    std::cout << part.obj_id << " " << part.name << " size_mm=(" << box.Size().transpose()
              << ") lines=" << CountEdges(part.wireframe, false)
              << " circles=" << part.wireframe.circles.size()
              << " seams=" << CountEdges(part.wireframe, true)
              << " order=" << part.wireframe.symmetries.discrete.size()
              << " continuous=" << part.wireframe.symmetries.continuous.size() << " "
              << part.material << " triangles=" << part.mesh.triangles.size() << "\n";
  }
}

TEST_F(CatalogueTest, FeatureCountsMatchTheDrawings) {
  for (const Part& part : *parts_) {
    SCOPED_TRACE(part.name);
    const Expected& expected = ExpectedParts().at(part.name);
    if (expected.lines >= 0) {
      EXPECT_EQ(CountEdges(part.wireframe, false), expected.lines);
    }
    EXPECT_EQ(static_cast<int>(part.wireframe.circles.size()), expected.circles);
    EXPECT_EQ(CountEdges(part.wireframe, true), expected.seams);
    EXPECT_EQ(static_cast<int>(part.wireframe.symmetries.discrete.size()), expected.discrete_order);
    EXPECT_EQ(static_cast<int>(part.wireframe.symmetries.continuous.size()), expected.continuous);
    // Seams only where they make the group finite: on solids of revolution.
    EXPECT_EQ(expected.seams > 0, expected.continuous > 0);
  }
  // The mirror-image screws have the same features.
  const auto find = [&](const std::string& name) {
    return *std::find_if(
        parts_->begin(), parts_->end(), [&](const Part& p) { return p.name == name; });
  };
  EXPECT_EQ(find("soma_a").wireframe.edges.size(), find("soma_b").wireframe.edges.size());
  EXPECT_NEAR(VisibleFeatureLength(find("soma_a").wireframe),
              VisibleFeatureLength(find("soma_b").wireframe),
              1e-9);
}

TEST_F(CatalogueTest, FeaturesLieOnMeshCreasesAndEveryCreaseIsAFeature) {
  const CatalogueOptions options;
  for (const Part& part : *parts_) {
    SCOPED_TRACE(part.name);
    EXPECT_TRUE(testing::FeaturesMatchCreases(part.mesh, part.wireframe, kCreaseRad, 24, 1e-9));
    for (const Circle3d& circle : part.wireframe.circles) {
      EXPECT_NEAR(circle.normal.norm(), 1.0, 1e-12);
      const long n = std::count_if(
          part.mesh.vertices_mm.begin(), part.mesh.vertices_mm.end(), [&](const auto& p) {
            return testing::OnCircle(p, circle, 1e-9);
          });
      EXPECT_EQ(n % 12, 0) << circle;
      EXPECT_LE(CircleSagitta(circle.radius_mm, static_cast<int>(n)), options.max_sagitta_mm)
          << circle;
    }
  }
}

TEST_F(CatalogueTest, SymmetriesMapMeshAndFeaturesOntoThemselvesAndAreComplete) {
  for (const Part& part : *parts_) {
    SCOPED_TRACE(part.name);
    const SymmetryGroup& group = part.wireframe.symmetries;
    ASSERT_FALSE(group.discrete.empty());
    EXPECT_TRUE(testing::SameIsometry(group.discrete.front(), Eigen::Isometry3d::Identity(), 0.0));
    for (const Eigen::Isometry3d& s : group.discrete) {
      EXPECT_TRUE(testing::MapsVerticesOntoThemselves(part.mesh, s, 1e-9)) << s.matrix();
      EXPECT_TRUE(testing::MapsFeaturesOntoThemselves(part.wireframe, s, 1e-9)) << s.matrix();
    }
    WireframeModel without_seams = part.wireframe;
    without_seams.edges.clear();
    for (const ContinuousSymmetry& c : group.continuous) {
      EXPECT_NEAR(c.axis.norm(), 1.0, 1e-12);
      for (const double angle : {0.37, 2.0, -1.1}) {
        EXPECT_TRUE(
            testing::MapsFeaturesOntoThemselves(without_seams, testing::AboutAxis(c, angle), 1e-9));
        // The seams make the model's own group finite (thesis Fig. 5-10).
        EXPECT_FALSE(testing::MapsFeaturesOntoThemselves(
            part.wireframe, testing::AboutAxis(c, angle), 1e-9));
      }
    }
    // Completeness: no rotation among the candidates maps the mesh onto itself without being in
    // the group. For solids of revolution, the turns about the axis belong to the continuous
    // symmetry; only the flip about x is in question.
    for (const Eigen::Isometry3d& candidate : testing::CandidateRotations()) {
      if (!testing::MapsVerticesOntoThemselves(part.mesh, candidate, 1e-9)) continue;
      if (!group.continuous.empty() && (candidate.linear() * Eigen::Vector3d::UnitZ()).z() > 0)
        continue;
      const bool listed =
          std::any_of(group.discrete.begin(), group.discrete.end(), [&](const auto& s) {
            if (group.continuous.empty()) return testing::SameIsometry(s, candidate, 1e-9);
            return (s.linear() * Eigen::Vector3d::UnitZ()).z() <
                   0;  // the listed flip, up to a turn
          });
      EXPECT_TRUE(listed) << "missing symmetry\n" << candidate.matrix();
    }
  }
}

TEST_F(CatalogueTest, SpoolAxleFitsTheSleeveBore) {
  const std::optional<Part> sleeve = FindCataloguePart(CatalogueOptions{}, "sleeve");
  const std::optional<Part> spool = FindCataloguePart(CatalogueOptions{}, "spool");
  ASSERT_TRUE(sleeve.has_value());
  ASSERT_TRUE(spool.has_value());
  const auto smallest_radius = [](const Part& p) {
    double r = std::numeric_limits<double>::infinity();
    for (const Circle3d& c : p.wireframe.circles) r = std::min(r, c.radius_mm);
    return r;
  };
  const double bore_mm = smallest_radius(*sleeve);
  const double axle_mm = smallest_radius(*spool);
  EXPECT_LT(axle_mm, bore_mm);
  EXPECT_GT(axle_mm, 0.97 * bore_mm);
  // Confusable: the same outer size.
  EXPECT_THAT(BoundingBox(spool->mesh).Size(), IsNear(BoundingBox(sleeve->mesh).Size(), 1e-9));
}

TEST(FindCataloguePart, ReturnsTheCataloguePartOrNothing) {
  const CatalogueOptions options{.max_sagitta_mm = 0.2};
  const std::vector<Part> parts = BuildCatalogue(options);
  for (const Part& part : parts) {
    const std::optional<Part> found = FindCataloguePart(options, part.name);
    ASSERT_TRUE(found.has_value()) << part.name;
    EXPECT_EQ(found->obj_id, part.obj_id);
    EXPECT_EQ(found->mesh.vertices_mm.size(), part.mesh.vertices_mm.size());
  }
  EXPECT_FALSE(FindCataloguePart(options, "no_such_part").has_value());
}

TEST(BuildCatalogue, FinerTessellationShrinksTheVolumeError) {
  const std::vector<Part> coarse = BuildCatalogue(CatalogueOptions{.max_sagitta_mm = 0.5});
  const std::vector<Part> fine = BuildCatalogue(CatalogueOptions{.max_sagitta_mm = 0.01});
  for (size_t i = 0; i < coarse.size(); ++i) {
    SCOPED_TRACE(coarse[i].name);
    const double exact = ExpectedParts().at(coarse[i].name).volume_mm3;
    const double coarse_error = std::abs(Volume(coarse[i].mesh) - exact);
    const double fine_error = std::abs(Volume(fine[i].mesh) - exact);
    EXPECT_LE(fine_error, coarse_error + 1e-6);
    EXPECT_LE(fine_error, SurfaceArea(fine[i].mesh) * 0.01);
    EXPECT_GE(fine[i].mesh.vertices_mm.size(), coarse[i].mesh.vertices_mm.size());
  }
}

TEST(CatalogueOptions, CheckRejectsBadSagitta) {
  EXPECT_THROW(BuildCatalogue(CatalogueOptions{.max_sagitta_mm = 0.0}), std::invalid_argument);
  EXPECT_THROW(FindCataloguePart(CatalogueOptions{.max_sagitta_mm = -1.0}, "pin"),
               std::invalid_argument);
}

TEST(BuildCatalogue, SeamsCanBeLeftOut) {
  for (const Part& part : BuildCatalogue(CatalogueOptions{.seams = false})) {
    EXPECT_EQ(CountEdges(part.wireframe, true), 0) << part.name;
  }
}

}  // namespace
}  // namespace palletlab::cad
