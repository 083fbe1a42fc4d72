#include "cad/stable_poses.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "cad/convex_hull.h"
#include "cad/part_catalogue.h"
#include "cad/triangle_mesh.h"
#include "tests/testing/eigen_matchers.h"

namespace palletlab::cad {
namespace {

// Prism over a polygon in x-y (counter-clockwise, star-shaped about its first corner, so the
// caps can be fanned from it), z from 0 to height_mm.
TriangleMesh ExtrudedPolygon(const std::vector<Eigen::Vector2d>& polygon, double height_mm) {
  TriangleMesh mesh;
  const int n = static_cast<int>(polygon.size());
  for (double z : {0.0, height_mm}) {
    for (const Eigen::Vector2d& p : polygon) mesh.vertices_mm.emplace_back(p.x(), p.y(), z);
  }
  for (int k = 0; k < n; ++k) {
    const int next = (k + 1) % n;
    mesh.triangles.emplace_back(k, next, n + next);
    mesh.triangles.emplace_back(k, n + next, n + k);
  }
  for (int k = 1; k + 1 < n; ++k) {
    mesh.triangles.emplace_back(0, k + 1, k);
    mesh.triangles.emplace_back(n, n + k, n + k + 1);
  }
  return mesh;
}

TriangleMesh Box(double x_mm, double y_mm, double z_mm) {
  return ExtrudedPolygon({{0, 0}, {x_mm, 0}, {x_mm, y_mm}, {0, y_mm}}, z_mm);
}

// Cylinder along z with caps fanned from their centres (coplanar interior hull points).
TriangleMesh Cylinder(double radius_mm, double height_mm, int segments) {
  TriangleMesh mesh;
  for (double z : {0.0, height_mm}) {
    for (int k = 0; k < segments; ++k) {
      const double angle = 2.0 * std::numbers::pi * k / segments;
      mesh.vertices_mm.emplace_back(radius_mm * std::cos(angle), radius_mm * std::sin(angle), z);
    }
  }
  const int bottom_centre = 2 * segments;
  const int top_centre = bottom_centre + 1;
  mesh.vertices_mm.emplace_back(0.0, 0.0, 0.0);
  mesh.vertices_mm.emplace_back(0.0, 0.0, height_mm);
  for (int k = 0; k < segments; ++k) {
    const int next = (k + 1) % segments;
    mesh.triangles.emplace_back(k, next, segments + next);
    mesh.triangles.emplace_back(k, segments + next, segments + k);
    mesh.triangles.emplace_back(bottom_centre, next, k);
    mesh.triangles.emplace_back(top_centre, segments + k, segments + next);
  }
  return mesh;
}

// L-shaped prism: arms 60 x 20 mm in x-y, 30 mm thick.
TriangleMesh LPrism() {
  return ExtrudedPolygon({{0, 0}, {60, 0}, {60, 20}, {20, 20}, {20, 60}, {0, 60}}, 30.0);
}

// Prism over an obtuse triangle: the face over the short side (100,0)-(110,20) is unstable.
TriangleMesh ObtuseWedge() { return ExtrudedPolygon({{0, 0}, {100, 0}, {110, 20}}, 30.0); }

// Solid angle of a rectangle with half-sides p, q seen from a point at distance h above its
// centre.
double RectangleSolidAngle(double p, double q, double h) {
  return 4.0 * std::asin(p * q / std::sqrt((p * p + h * h) * (q * q + h * h)));
}

void ExpectVerifiedAndNormalised(const TriangleMesh& mesh, const std::vector<StablePose>& poses) {
  double total = 0.0;
  for (const StablePose& pose : poses) {
    total += pose.probability;
    const StablePoseVerification check = VerifyStablePose(mesh, pose, 1e-6);
    EXPECT_TRUE(check.valid) << pose << "\n" << check;
    EXPECT_NEAR(check.min_vertex_z_mm, 0.0, 1e-6) << pose;
    EXPECT_LE(check.max_contact_abs_z_mm, 1e-6) << pose;
    EXPECT_NEAR(check.com_inside_margin_mm, pose.stability_margin_mm, 1e-6) << pose;
    const Eigen::Vector3d com_in_rest = pose.rest_from_part * CentreOfMass(mesh);
    EXPECT_NEAR(com_in_rest.z(), pose.com_height_mm, 1e-9) << pose;
    // The outward face normal points down once at rest.
    EXPECT_NEAR((pose.rest_from_part.linear() * pose.face_normal_in_part).z(), -1.0, 1e-12);
  }
  EXPECT_NEAR(total, 1.0, 1e-9);
  for (size_t i = 1; i < poses.size(); ++i) {
    EXPECT_GE(poses[i - 1].probability, poses[i].probability);
  }
}

// Independent estimator of the same quasi-static model: drop the part in uniformly random
// orientations, find the first face by casting the ray from the centre of mass along gravity,
// then physically tip the rigid hull point set: rotate it about the contact point or edge
// nearest to the centre of mass's ground projection until the next point touches, until the
// centre of mass is over the contact polygon. Returns the frequency of each final hull face.
class DropSimulator {
 public:
  explicit DropSimulator(const TriangleMesh& mesh)
      : hull_(ComputeConvexHull({}, mesh.vertices_mm)), com_(CentreOfMass(mesh)) {}

  const ConvexHull& Hull() const { return hull_; }

  std::map<int, double> Frequencies(int drops, unsigned seed) const {
    std::mt19937 rng(seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    std::map<int, double> frequency;
    for (int i = 0; i < drops; ++i) {
      const Eigen::Vector3d down(normal(rng), normal(rng), normal(rng));
      frequency[Drop(down.normalized())] += 1.0 / drops;
    }
    return frequency;
  }

 private:
  int Drop(const Eigen::Vector3d& down_in_part) const {
    // The ray leaves through the face maximising n·d / (distance of the face plane from c).
    int first = 0;
    double best = -std::numeric_limits<double>::infinity();
    for (size_t f = 0; f < hull_.faces.size(); ++f) {
      const ConvexHullFace& face = hull_.faces[f];
      const double ratio = face.normal.dot(down_in_part) / (face.offset_mm - face.normal.dot(com_));
      if (ratio > best) {
        best = ratio;
        first = static_cast<int>(f);
      }
    }
    Eigen::Matrix3d world_R_part =
        Eigen::Quaterniond::FromTwoVectors(hull_.faces[first].normal, -Eigen::Vector3d::UnitZ())
            .toRotationMatrix();
    std::vector<Eigen::Vector3d> points;
    for (const Eigen::Vector3d& v : hull_.vertices_mm) points.push_back(world_R_part * (v - com_));
    Eigen::Vector3d com = Eigen::Vector3d::Zero();
    constexpr double kContact = 1e-7;
    for (int step = 0; step < 1000; ++step) {
      double ground = std::numeric_limits<double>::infinity();
      for (const Eigen::Vector3d& p : points) ground = std::min(ground, p.z());
      std::vector<Eigen::Vector2d> contacts;
      for (const Eigen::Vector3d& p : points) {
        if (p.z() < ground + kContact) contacts.push_back(p.head<2>());
      }
      const auto [inside, pivot] = NearestContact(contacts, com.head<2>());
      if (inside) {
        const Eigen::Vector3d final_down = world_R_part.transpose() * -Eigen::Vector3d::UnitZ();
        int face = 0;
        for (size_t f = 1; f < hull_.faces.size(); ++f) {
          if (hull_.faces[f].normal.dot(final_down) > hull_.faces[face].normal.dot(final_down)) {
            face = static_cast<int>(f);
          }
        }
        return face;
      }
      // Tip towards the centre of mass about the horizontal axis through the pivot.
      const Eigen::Vector2d toward = (com.head<2>() - pivot).normalized();
      double angle = std::numeric_limits<double>::infinity();
      for (const Eigen::Vector3d& p : points) {
        const double reach = (p.head<2>() - pivot).dot(toward);
        if (reach > kContact) angle = std::min(angle, std::atan2(p.z() - ground, reach));
      }
      const Eigen::Vector3d axis =
          Eigen::Vector3d::UnitZ().cross(Eigen::Vector3d(toward.x(), toward.y(), 0.0));
      const Eigen::Matrix3d tip = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
      const Eigen::Vector3d centre(pivot.x(), pivot.y(), ground);
      for (Eigen::Vector3d& p : points) p = centre + tip * (p - centre);
      com = centre + tip * (com - centre);
      world_R_part = tip * world_R_part;
    }
    ADD_FAILURE() << "drop did not settle";
    return -1;
  }

  // Whether `point` lies strictly inside the convex hull of `contacts`, and else the nearest
  // point of that hull.
  static std::pair<bool, Eigen::Vector2d> NearestContact(std::vector<Eigen::Vector2d> contacts,
                                                         const Eigen::Vector2d& point) {
    // Andrew's monotone chain for the 2-D hull, counter-clockwise.
    std::sort(contacts.begin(), contacts.end(), [](const auto& a, const auto& b) {
      return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
    });
    const auto cross =
        [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
          return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
        };
    std::vector<Eigen::Vector2d> ring;
    for (int pass = 0; pass < 2; ++pass) {
      const size_t start = ring.size();
      for (const Eigen::Vector2d& p : contacts) {
        while (ring.size() >= start + 2 && cross(ring[ring.size() - 2], ring.back(), p) <= 1e-12) {
          ring.pop_back();
        }
        ring.push_back(p);
      }
      ring.pop_back();
      std::reverse(contacts.begin(), contacts.end());
    }
    if (ring.empty()) ring.push_back(contacts.front());
    bool inside = ring.size() >= 3;
    double nearest = std::numeric_limits<double>::infinity();
    Eigen::Vector2d nearest_point = ring.front();
    for (size_t k = 0; k < ring.size(); ++k) {
      const Eigen::Vector2d& a = ring[k];
      const Eigen::Vector2d& b = ring[(k + 1) % ring.size()];
      if (ring.size() >= 3 && cross(a, b, point) <= 1e-9 * (b - a).norm()) inside = false;
      const Eigen::Vector2d edge = b - a;
      const double t = edge.squaredNorm() > 0.0
                           ? std::clamp((point - a).dot(edge) / edge.squaredNorm(), 0.0, 1.0)
                           : 0.0;
      if ((a + t * edge - point).norm() < nearest) {
        nearest = (a + t * edge - point).norm();
        nearest_point = a + t * edge;
      }
    }
    return {inside, nearest_point};
  }

  ConvexHull hull_;
  Eigen::Vector3d com_;
};

// Frequencies of the drop simulation agree with the computed probabilities.
void ExpectDropsAgree(const TriangleMesh& mesh, const std::vector<StablePose>& poses) {
  const DropSimulator simulator(mesh);
  const std::map<int, double> frequency = simulator.Frequencies(20000, 1234);
  double matched = 0.0;
  double largest_difference = 0.0;
  for (const StablePose& pose : poses) {
    const auto it = frequency.find(pose.hull_face_index);
    const double observed = it == frequency.end() ? 0.0 : it->second;
    EXPECT_NEAR(observed, pose.probability, 0.02) << pose;
    matched += observed;
    largest_difference = std::max(largest_difference, std::abs(observed - pose.probability));
  }
  std::printf("drop cross-check: %zu poses, largest |frequency - probability| = %.4f\n",
              poses.size(),
              largest_difference);
  // No drop ended on a face that is not a stable pose.
  EXPECT_NEAR(matched, 1.0, 1e-9);
}

TEST(ComputeStablePoses, CubeRestsOnEachFaceWithProbabilityOneSixth) {
  const TriangleMesh cube = Box(40.0, 40.0, 40.0);
  const std::vector<StablePose> poses = ComputeStablePoses({}, cube);
  ASSERT_EQ(poses.size(), 6u);
  for (const StablePose& pose : poses) {
    EXPECT_NEAR(pose.probability, 1.0 / 6.0, 1e-12) << pose;
    EXPECT_NEAR(pose.com_height_mm, 20.0, 1e-9) << pose;
    EXPECT_NEAR(pose.stability_margin_mm, 20.0, 1e-9) << pose;
    EXPECT_EQ(pose.contact_polygon_mm.size(), 4u) << pose;
  }
  ExpectVerifiedAndNormalised(cube, poses);
}

TEST(ComputeStablePoses, BoxFacePairsMatchAnalyticSolidAngles) {
  const double a = 20.0;
  const double b = 30.0;
  const double c = 50.0;
  const TriangleMesh box = Box(a, b, c);
  const std::vector<StablePose> poses = ComputeStablePoses({}, box);
  ASSERT_EQ(poses.size(), 6u);
  // Face pair with normal along axis k: a rectangle of the other two half-sides, seen from
  // half the k side away.
  const Eigen::Vector3d half(a / 2, b / 2, c / 2);
  for (const StablePose& pose : poses) {
    int axis = 0;
    pose.face_normal_in_part.cwiseAbs().maxCoeff(&axis);
    const double expected =
        RectangleSolidAngle(half[(axis + 1) % 3], half[(axis + 2) % 3], half[axis]) /
        (4.0 * std::numbers::pi);
    EXPECT_NEAR(pose.probability, expected, 1e-12) << pose;
    EXPECT_NEAR(pose.com_height_mm, half[axis], 1e-9) << pose;
  }
  // Most likely on the largest face (b x c), least on the smallest (a x b).
  EXPECT_NEAR(std::abs(poses.front().face_normal_in_part.x()), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(poses.back().face_normal_in_part.z()), 1.0, 1e-12);
  ExpectVerifiedAndNormalised(box, poses);
  ExpectDropsAgree(box, poses);
}

TEST(ComputeStablePoses, TallThinCylinderLiesOnItsSide) {
  const TriangleMesh cylinder = Cylinder(5.0, 100.0, 48);
  const std::vector<StablePose> poses = ComputeStablePoses({}, cylinder);
  ASSERT_EQ(poses.size(), 50u);
  double on_ends = 0.0;
  for (const StablePose& pose : poses) {
    if (std::abs(pose.face_normal_in_part.z()) > 0.5) on_ends += pose.probability;
  }
  // A cone of half-angle atan(5/50) on each end bounds the caps' solid angle from above; the
  // inscribed 48-gon keeps more than 99 % of it.
  const double cone = 2.0 * (1.0 - std::cos(std::atan(5.0 / 50.0))) / 2.0;
  EXPECT_LT(on_ends, cone);
  EXPECT_GT(on_ends, 0.99 * cone);
  EXPECT_GT(1.0 - on_ends, 0.99);
  ExpectVerifiedAndNormalised(cylinder, poses);
  ExpectDropsAgree(cylinder, poses);
}

TEST(ComputeStablePoses, LPrismTipsOffTheEndsOfItsArms) {
  const TriangleMesh l_prism = LPrism();
  const std::vector<StablePose> poses = ComputeStablePoses({}, l_prism);
  // Hull: a pentagonal prism (the inner corner bridged by one face). The centre of mass
  // (22, 22, 15) lies beyond the 20 mm wide arm ends x = 60 and y = 60, so those two faces are
  // unstable and five poses remain.
  EXPECT_THAT(CentreOfMass(l_prism), testing::IsNear(Eigen::Vector3d(22.0, 22.0, 15.0), 1e-9));
  ASSERT_EQ(poses.size(), 5u);
  for (const StablePose& pose : poses) {
    EXPECT_LT(pose.face_normal_in_part.x(), 1.0 - 1e-6) << pose;
    EXPECT_LT(pose.face_normal_in_part.y(), 1.0 - 1e-6) << pose;
  }
  ExpectVerifiedAndNormalised(l_prism, poses);
  ExpectDropsAgree(l_prism, poses);
}

TEST(ComputeStablePoses, UnstableWedgeFaceTipsOntoTheBase) {
  const TriangleMesh wedge = ObtuseWedge();
  const std::vector<StablePose> poses = ComputeStablePoses({}, wedge);
  ASSERT_EQ(poses.size(), 4u);
  const Eigen::Vector3d com = CentreOfMass(wedge);
  const ConvexHull hull = ComputeConvexHull({}, wedge.vertices_mm);
  double base_angle = 0.0;
  double unstable_angle = 0.0;
  const Eigen::Vector3d unstable_normal = Eigen::Vector3d(20.0, -10.0, 0.0).normalized();
  for (const ConvexHullFace& face : hull.faces) {
    std::vector<Eigen::Vector3d> corners;
    for (int v : face.vertex_indices) corners.push_back(hull.vertices_mm[v]);
    if (face.normal.y() < -1.0 + 1e-12) base_angle = PolygonSolidAngle(corners, com);
    if (face.normal.dot(unstable_normal) > 1.0 - 1e-12) {
      unstable_angle = PolygonSolidAngle(corners, com);
    }
  }
  ASSERT_GT(unstable_angle, 0.0);
  bool found_base = false;
  for (const StablePose& pose : poses) {
    EXPECT_LT(pose.face_normal_in_part.dot(unstable_normal), 1.0 - 1e-6) << pose;
    if (pose.face_normal_in_part.y() < -1.0 + 1e-12) {
      found_base = true;
      EXPECT_NEAR(pose.probability, (base_angle + unstable_angle) / (4.0 * std::numbers::pi), 1e-12)
          << pose;
    }
  }
  EXPECT_TRUE(found_base);
  ExpectVerifiedAndNormalised(wedge, poses);
  ExpectDropsAgree(wedge, poses);
}

// Many small, unstable faces: tipping over edges and pivoting about corners both occur.
TEST(ComputeStablePoses, RandomPolyhedronAgreesWithDrops) {
  std::mt19937 rng(77);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 40; ++i) {
    const Eigen::Vector3d direction(normal(rng), normal(rng), normal(rng));
    points.push_back(direction.normalized().cwiseProduct(Eigen::Vector3d(50.0, 30.0, 15.0)));
  }
  const ConvexHull hull = ComputeConvexHull({}, points);
  TriangleMesh polyhedron{.vertices_mm = hull.vertices_mm, .triangles = {}};
  for (const ConvexHullFace& face : hull.faces) {
    for (size_t k = 1; k + 1 < face.vertex_indices.size(); ++k) {
      polyhedron.triangles.emplace_back(
          face.vertex_indices[0], face.vertex_indices[k], face.vertex_indices[k + 1]);
    }
  }
  ASSERT_TRUE(IsClosedManifold(polyhedron));
  const std::vector<StablePose> poses = ComputeStablePoses({}, polyhedron);
  EXPECT_LT(poses.size(), hull.faces.size());
  ExpectVerifiedAndNormalised(polyhedron, poses);
  ExpectDropsAgree(polyhedron, poses);
}

TEST(ComputeStablePoses, MinProbabilityDropsUnlikelyPoses) {
  const TriangleMesh cylinder = Cylinder(5.0, 100.0, 48);
  const std::vector<StablePose> poses = ComputeStablePoses({.min_probability = 0.01}, cylinder);
  EXPECT_EQ(poses.size(), 48u);
  for (const StablePose& pose : poses) EXPECT_GE(pose.probability, 0.01) << pose;
}

TEST(PolygonSolidAngle, BoxFacesSeenFromInsideCoverTheSphere) {
  const TriangleMesh box = Box(20.0, 30.0, 50.0);
  const ConvexHull hull = ComputeConvexHull({}, box.vertices_mm);
  const Eigen::Vector3d viewpoint(3.0, 7.0, 41.0);  // off-centre
  double total = 0.0;
  for (const ConvexHullFace& face : hull.faces) {
    std::vector<Eigen::Vector3d> corners;
    for (int v : face.vertex_indices) corners.push_back(hull.vertices_mm[v]);
    total += PolygonSolidAngle(corners, viewpoint);
  }
  EXPECT_NEAR(total, 4.0 * std::numbers::pi, 1e-12);
}

TEST(StablePoseOptions, CheckRejectsOutOfRangeFields) {
  EXPECT_THROW(StablePoseOptions{.min_probability = 1.5}.Check(), std::invalid_argument);
  EXPECT_THROW(StablePoseOptions{.coplanar_tolerance_mm = -1.0}.Check(), std::invalid_argument);
  EXPECT_THROW(StablePoseOptions{.max_tipping_steps = 0}.Check(), std::invalid_argument);
  EXPECT_NO_THROW(StablePoseOptions{}.Check());
}

}  // namespace
}  // namespace palletlab::cad

namespace palletlab::cad {
namespace {

TEST(GroupStablePositions, CylinderSideFacetsMergeIntoOnePositionUnderItsAxis) {
  const std::optional<Part> shaft = FindCataloguePart({}, "long_shaft");
  ASSERT_TRUE(shaft.has_value());
  const auto faces = ComputeStablePoses({}, shaft->mesh);
  const auto positions = GroupStablePositions(faces, shaft->wireframe.symmetries);
  // Lying on its side (all facets) and standing on an end (both ends, by the flip).
  ASSERT_EQ(positions.size(), 2u);
  EXPECT_GT(faces.size(), 20u);
  EXPECT_GT(positions[0].probability, 0.9);
  EXPECT_EQ(positions[0].poses.size() + positions[1].poses.size(), faces.size());
  EXPECT_EQ(positions[1].poses.size(), 2u);
  EXPECT_NEAR(positions[0].probability + positions[1].probability, 1.0, 1e-9);
}

TEST(GroupStablePositions, WithoutSymmetriesEveryFaceIsItsOwnPosition) {
  const std::optional<Part> shaft = FindCataloguePart({}, "long_shaft");
  ASSERT_TRUE(shaft.has_value());
  const auto faces = ComputeStablePoses({}, shaft->mesh);
  EXPECT_EQ(GroupStablePositions(faces, SymmetryGroup{}).size(), faces.size());
}

}  // namespace
}  // namespace palletlab::cad
