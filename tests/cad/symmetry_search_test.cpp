#include "cad/symmetry_search.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "cad/feature_extraction.h"
#include "cad/triangle_mesh.h"
#include "cad/wireframe_model.h"
#include "tests/cad/test_meshes.h"

namespace palletlab::cad {
namespace {

using test_meshes::Box;
using test_meshes::Cylinder;
using test_meshes::HexPrismWithBore;
using test_meshes::LProfile;
using test_meshes::Prism;
using test_meshes::SteppedCylinder;

constexpr double kAngleTolRad = 1e-6;
constexpr double kDistanceTolMm = 1e-6;
constexpr double kPi = std::numbers::pi;

// The group found from the mesh's extracted wireframe.
SymmetryGroup SymmetriesOf(const TriangleMesh& mesh) {
  return FindSymmetries({}, ExtractWireframe({}, mesh).model);
}

Eigen::Isometry3d RotationAbout(const Eigen::Vector3d& axis,
                                double angle_rad,
                                const Eigen::Vector3d& point_mm = Eigen::Vector3d::Zero()) {
  return Eigen::Translation3d(point_mm) * Eigen::AngleAxisd(angle_rad, axis.normalized()) *
         Eigen::Translation3d(-point_mm);
}

// The proper rotations of a box centred at the origin: signed permutations of the axes with
// determinant +1 that only exchange axes of equal size.
SymmetryGroup BoxGroup(const Eigen::Vector3d& size_mm) {
  SymmetryGroup group;
  std::vector<int> permutation{0, 1, 2};
  do {
    if (size_mm(permutation[0]) != size_mm(0) || size_mm(permutation[1]) != size_mm(1)) continue;
    for (int signs = 0; signs < 8; ++signs) {
      Eigen::Matrix3d r = Eigen::Matrix3d::Zero();
      for (int i = 0; i < 3; ++i) r(permutation[i], i) = (signs >> i & 1) ? -1.0 : 1.0;
      if (r.determinant() < 0.0 || r.isIdentity()) continue;
      group.discrete.push_back(Eigen::Isometry3d(r));
    }
  } while (std::next_permutation(permutation.begin(), permutation.end()));
  return group;
}

// Every product of two elements is an element: the group is closed.
void ExpectClosed(const SymmetryGroup& group) {
  for (const Eigen::Isometry3d& a : group.discrete) {
    for (const Eigen::Isometry3d& b : group.discrete) {
      const Eigen::Isometry3d product = a * b;
      const bool member = std::any_of(
          group.discrete.begin(), group.discrete.end(), [&](const Eigen::Isometry3d& s) {
            SymmetryGroup x, y;
            x.continuous = y.continuous = group.continuous;
            x.discrete = {s};
            y.discrete = {product};
            return AreEquivalent(x, y, 1e-6, 1e-6);
          });
      EXPECT_TRUE(member) << "product not in " << group;
    }
  }
}

void ExpectGroup(const SymmetryGroup& found, const SymmetryGroup& expected) {
  EXPECT_TRUE(AreEquivalent(found, expected, kAngleTolRad, kDistanceTolMm))
      << "found " << found << "\nexpected " << expected;
  ASSERT_FALSE(found.discrete.empty());
  EXPECT_TRUE(found.discrete.front().isApprox(Eigen::Isometry3d::Identity(), 0.0))
      << "identity first";
  ExpectClosed(found);
}

TEST(FindSymmetries, BoxWithThreeDifferentSidesHasFourRotations) {
  const SymmetryGroup found = SymmetriesOf(Box({30, 20, 10}));
  EXPECT_EQ(found.discrete.size(), 4u) << found;
  EXPECT_TRUE(found.continuous.empty());
  ExpectGroup(found, BoxGroup({30, 20, 10}));
}

TEST(FindSymmetries, SquarePrismHasEightRotations) {
  const SymmetryGroup found = SymmetriesOf(Box({20, 20, 40}));
  EXPECT_EQ(found.discrete.size(), 8u) << found;
  ExpectGroup(found, BoxGroup({20, 20, 40}));
}

TEST(FindSymmetries, CubeHasTwentyFourRotations) {
  const SymmetryGroup found = SymmetriesOf(Box({28.5, 28.5, 28.5}));
  EXPECT_EQ(found.discrete.size(), 24u) << found;
  ExpectGroup(found, BoxGroup({28.5, 28.5, 28.5}));
}

TEST(FindSymmetries, LPrismWithUnequalLegsHasNone) {
  const SymmetryGroup found = SymmetriesOf(Prism(LProfile(85, 57, 28.5), 29, 3));
  ExpectGroup(found, SymmetryGroup{});
}

TEST(FindSymmetries, LPrismWithEqualLegsTurnsOverAboutItsDiagonal) {
  const SymmetryGroup found = SymmetriesOf(Prism(LProfile(57, 57, 28.5), 29, 3));
  SymmetryGroup expected;
  expected.discrete.push_back(RotationAbout({1, 1, 0}, kPi, {0, 0, 14.5}));
  ExpectGroup(found, expected);
}

TEST(FindSymmetries, CylinderHasAnAxisAndAFlip) {
  const SymmetryGroup found = SymmetriesOf(Cylinder(12.5, 40, 48));
  SymmetryGroup expected;
  expected.continuous.push_back(
      ContinuousSymmetry{.axis = Eigen::Vector3d::UnitZ(), .offset_mm = {0, 0, 20}});
  // Any half turn about a line through the centre perpendicular to the axis.
  expected.discrete.push_back(RotationAbout({1, 2, 0}, kPi, {0, 0, 20}));
  EXPECT_EQ(found.continuous.size(), 1u) << found;
  EXPECT_EQ(found.discrete.size(), 2u) << found;
  ExpectGroup(found, expected);
}

TEST(FindSymmetries, SteppedCylinderHasAnAxisButNoFlip) {
  const SymmetryGroup found = SymmetriesOf(SteppedCylinder({15, 6}, {10, 25}, 36));
  SymmetryGroup expected;
  expected.continuous.push_back(
      ContinuousSymmetry{.axis = Eigen::Vector3d::UnitZ(), .offset_mm = {0, 0, 0}});
  ExpectGroup(found, expected);
}

SymmetryGroup HexGroup(double height_mm) {
  SymmetryGroup group;
  for (int k = 1; k < 6; ++k) group.discrete.push_back(RotationAbout({0, 0, 1}, kPi / 3 * k));
  for (int m = 0; m < 6; ++m) {
    group.discrete.push_back(RotationAbout(
        {std::cos(kPi / 6 * m), std::sin(kPi / 6 * m), 0}, kPi, {0, 0, height_mm / 2}));
  }
  return group;
}

TEST(FindSymmetries, HexPrismWithBoreHasTwelve) {
  const SymmetryGroup found = SymmetriesOf(HexPrismWithBore(20, 8, 15, 24));
  EXPECT_EQ(found.discrete.size(), 12u) << found;
  ExpectGroup(found, HexGroup(15));
}

TEST(FindSymmetries, RigidMotionConjugatesTheGroup) {
  std::mt19937 random(99);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int trial = 0; trial < 3; ++trial) {
    SCOPED_TRACE(trial);
    const Eigen::Isometry3d world_from_part =
        Eigen::Translation3d(200 * uniform(random), 200 * uniform(random), 200 * uniform(random)) *
        Eigen::AngleAxisd(
            kPi * uniform(random),
            Eigen::Vector3d(uniform(random), uniform(random), uniform(random)).normalized());
    WireframeModel exact;
    exact.symmetries = HexGroup(15);
    const SymmetryGroup expected = Transformed(exact, world_from_part).symmetries;
    const SymmetryGroup found =
        SymmetriesOf(Transformed(HexPrismWithBore(20, 8, 15, 24), world_from_part));
    EXPECT_TRUE(AreEquivalent(found, expected, 1e-6, 1e-5)) << found << "\n" << expected;
  }
}

// A flange as an exact model: two faces with a central circle and six bolt holes each.
WireframeModel Flange() {
  WireframeModel model;
  for (double z : {0.0, 10.0}) {
    model.circles.push_back(Circle3d{.centre_mm = {0, 0, z}, .radius_mm = 30});
    for (int k = 0; k < 6; ++k) {
      model.circles.push_back(
          Circle3d{.centre_mm = {22 * std::cos(kPi / 3 * k), 22 * std::sin(kPi / 3 * k), z},
                   .radius_mm = 3});
    }
  }
  return model;
}

TEST(FindSymmetries, CirclesOffTheAxisGiveADiscreteGroup) {
  ExpectGroup(FindSymmetries({}, Flange()), HexGroup(10));
}

TEST(FindSymmetries, SeamEdgesDoNotCount) {
  // A cylinder as a CAD system models it: two circles and four seams (thesis Fig. 5-10).
  WireframeModel model;
  model.circles = {Circle3d{.centre_mm = {0, 0, 0}, .radius_mm = 10},
                   Circle3d{.centre_mm = {0, 0, 30}, .radius_mm = 10}};
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d p(10 * std::cos(kPi / 2 * k), 10 * std::sin(kPi / 2 * k), 0);
    model.vertices_mm.push_back(p);
    model.vertices_mm.push_back(p + Eigen::Vector3d(0, 0, 30));
    model.edges.push_back(WireframeEdge{.start = 2 * k, .end = 2 * k + 1, .seam = true});
  }
  const SymmetryGroup found = FindSymmetries({}, model);
  SymmetryGroup expected;
  expected.continuous.push_back(
      ContinuousSymmetry{.axis = Eigen::Vector3d::UnitZ(), .offset_mm = {0, 0, 15}});
  expected.discrete.push_back(RotationAbout({1, 0, 0}, kPi, {0, 0, 15}));
  ExpectGroup(found, expected);
}

TEST(FindSymmetries, ALineOffTheAxisBreaksTheContinuousSymmetry) {
  WireframeModel model;
  model.circles = {Circle3d{.centre_mm = {0, 0, 0}, .radius_mm = 10},
                   Circle3d{.centre_mm = {0, 0, 30}, .radius_mm = 10}};
  model.vertices_mm = {{10, 0, 0}, {10, 0, 30}};
  model.edges = {WireframeEdge{.start = 0, .end = 1}};
  SymmetryGroup expected;
  expected.discrete.push_back(RotationAbout({1, 0, 0}, kPi, {0, 0, 15}));
  ExpectGroup(FindSymmetries({}, model), expected);
}

TEST(FindSymmetries, EmptyModelHasTheIdentityOnly) {
  ExpectGroup(FindSymmetries({}, WireframeModel{}), SymmetryGroup{});
}

TEST(FindSymmetries, RejectsBadOptions) {
  EXPECT_THROW(FindSymmetries({.distance_tolerance_mm = 0}, WireframeModel{}),
               std::invalid_argument);
  EXPECT_THROW(FindSymmetries({.angle_tolerance_deg = -1}, WireframeModel{}),
               std::invalid_argument);
}

TEST(AreEquivalent, IgnoresOrderButNotMissingElements) {
  const SymmetryGroup group = BoxGroup({30, 20, 10});
  SymmetryGroup reversed = group;
  std::reverse(reversed.discrete.begin(), reversed.discrete.end());
  EXPECT_TRUE(AreEquivalent(group, reversed, 1e-9, 1e-9));
  SymmetryGroup missing = group;
  missing.discrete.pop_back();
  EXPECT_FALSE(AreEquivalent(group, missing, 1e-9, 1e-9));
  SymmetryGroup moved = group;
  moved.discrete.back().translation() += Eigen::Vector3d(0, 0, 1);
  EXPECT_FALSE(AreEquivalent(group, moved, 1e-9, 0.5));
}

}  // namespace
}  // namespace palletlab::cad
