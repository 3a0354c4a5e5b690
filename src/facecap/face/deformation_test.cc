#include "facecap/face/deformation.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <random>

#include "facecap/face/expressions.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

class DefaultFace : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    model_ = new FaceModel(DefaultFaceModel());
    deformer_ = new FaceDeformer(*model_);
  }
  static void TearDownTestSuite() {
    delete deformer_;
    delete model_;
  }
  static Eigen::VectorXd Zero() { return Eigen::VectorXd::Zero(ContractionCount(model_->muscles)); }
  static int Index(const std::string& name) {
    const std::vector<std::string> names = ContractionNames(model_->muscles);
    const auto it = std::find(names.begin(), names.end(), name);
    EXPECT_NE(it, names.end()) << name;
    return static_cast<int>(it - names.begin());
  }
  static int MarkerWithRole(const std::string& group, const std::string& role) {
    for (int i : model_->layout.Group(group)) {
      if (model_->layout.markers[i].role == role) return i;
    }
    ADD_FAILURE() << group << " " << role;
    return 0;
  }
  static int Flips(const std::vector<Eigen::Vector3d>& vertices) {
    const Mesh& mesh = model_->neutral_mesh;
    int flips = 0;
    for (int t = 0; t < static_cast<int>(mesh.triangles.size()); ++t) {
      if (TriangleNormal(mesh, vertices, t).dot(TriangleNormal(mesh, mesh.vertices, t)) <= 0.0) {
        ++flips;
      }
    }
    return flips;
  }
  static FaceModel* model_;
  static FaceDeformer* deformer_;
};
FaceModel* DefaultFace::model_ = nullptr;
FaceDeformer* DefaultFace::deformer_ = nullptr;

constexpr DeformMode kModes[] = {DeformMode::kLinear, DeformMode::kSequential};

TEST_F(DefaultFace, LayoutHasTheGroupsOfIssueThree) {
  const MarkerLayout& layout = model_->layout;
  EXPECT_GE(layout.markers.size(), 40u);
  EXPECT_LE(layout.markers.size(), 60u);
  EXPECT_GE(layout.Group("rigid").size(), 6u);
  EXPECT_EQ(layout.Group("eye_left").size(), 4u);
  EXPECT_EQ(layout.Group("eye_right").size(), 4u);
  EXPECT_EQ(layout.Group("mouth").size(), 6u);
  EXPECT_GE(layout.Group("brow_left").size(), 3u);
  EXPECT_GE(layout.Group("brow_right").size(), 3u);
  for (const std::string& role : MouthHexagonRoles()) MarkerWithRole("mouth", role);
  EXPECT_GE(model_->muscles.muscles.size(), 18u);
}

TEST_F(DefaultFace, ZeroContractionIsTheIdentity) {
  for (DeformMode mode : kModes) {
    const DeformedFace face = deformer_->Deform(Zero(), mode);
    EXPECT_EQ(face.vertices, model_->neutral_mesh.vertices);
  }
}

TEST_F(DefaultFace, LinearModeIsExactlyLinear) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> uniform(-0.25, 1.0);
  Eigen::VectorXd a = Zero(), b = Zero();
  for (int j = 0; j < a.size(); ++j) {
    a[j] = uniform(random);
    b[j] = uniform(random);
  }
  const std::vector<Eigen::Vector3d>& x0 = model_->neutral_mesh.vertices;
  const auto fa = deformer_->DeformVertices(a, DeformMode::kLinear);
  const auto fb = deformer_->DeformVertices(b, DeformMode::kLinear);
  const auto fab = deformer_->DeformVertices(a + b, DeformMode::kLinear);
  const auto f3a = deformer_->DeformVertices(3.0 * a, DeformMode::kLinear);
  for (size_t v = 0; v < x0.size(); ++v) {
    ASSERT_LT(((fab[v] - x0[v]) - (fa[v] - x0[v]) - (fb[v] - x0[v])).norm(), 1e-9) << v;
    ASSERT_LT(((f3a[v] - x0[v]) - 3.0 * (fa[v] - x0[v])).norm(), 1e-9) << v;
  }
  // And the sequential mode is not (the muscles act on moved skin).
  const auto sa = deformer_->DeformVertices(a, DeformMode::kSequential);
  const auto s3a = deformer_->DeformVertices(3.0 * a, DeformMode::kSequential);
  double largest = 0.0;
  for (size_t v = 0; v < x0.size(); ++v) {
    largest = std::max(largest, ((s3a[v] - x0[v]) - 3.0 * (sa[v] - x0[v])).norm());
  }
  EXPECT_GT(largest, 1e-3);
}

TEST_F(DefaultFace, AVertexOutsideAMuscleZoneDoesNotMove) {
  const std::vector<Eigen::Vector3d>& x0 = model_->neutral_mesh.vertices;
  for (size_t j = 0; j < model_->muscles.muscles.size(); ++j) {
    const LinearMuscle& m = model_->muscles.muscles[j];
    Eigen::VectorXd c = Zero();
    c[static_cast<int>(j)] = 1.0;
    for (DeformMode mode : kModes) {
      const auto moved = deformer_->DeformVertices(c, mode);
      int outside = 0, inside_moved = 0;
      for (size_t v = 0; v < x0.size(); ++v) {
        const Eigen::Vector3d d = x0[v] - m.attachment_mm;
        const double angle = std::acos(std::clamp(
            d.normalized().dot((m.insertion_mm - m.attachment_mm).normalized()), -1.0, 1.0));
        if (d.norm() > m.falloff_end_mm + 1.0 || angle > m.zone_angle_rad + 0.05) {
          ++outside;
          ASSERT_EQ(moved[v], x0[v]) << m.name << " vertex " << v;
        } else if (moved[v] != x0[v]) {
          ++inside_moved;
        }
      }
      EXPECT_GT(outside, 1000) << m.name;
      EXPECT_GT(inside_moved, 10) << m.name;
    }
  }
}

// Waters' displacement written out as the header states it, for every point.
Eigen::Vector3d WatersReference(const LinearMuscle& m, const Eigen::Vector3d& p) {
  const Eigen::Vector3d to_point = p - m.attachment_mm;
  const double distance = to_point.norm();
  if (distance <= 0.0 || distance > m.falloff_end_mm) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d fibre = (m.insertion_mm - m.attachment_mm).normalized();
  const double mu = std::acos(std::clamp(to_point.dot(fibre) / distance, -1.0, 1.0));
  if (mu >= m.zone_angle_rad) return Eigen::Vector3d::Zero();
  const double rs = m.falloff_start_mm, rf = m.falloff_end_mm;
  const double radial = distance < rs ? std::cos((1.0 - distance / rs) * M_PI_2)
                                      : std::cos((distance - rs) / (rf - rs) * M_PI_2);
  return -m.strength_mm * std::cos(mu / m.zone_angle_rad * M_PI_2) * radial / distance * to_point;
}

TEST_F(DefaultFace, WatersFieldTurnsAwayOnlyPointsOutsideTheZone) {
  // Points on the zone's edges, within rounding of them, and anywhere around: the field's early
  // answers (squared distance, cosine) must agree with the formula to the bit.
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int on_edge_inside = 0;
  for (const LinearMuscle& m : model_->muscles.muscles) {
    const WatersField field(m);
    const Eigen::Vector3d fibre = (m.insertion_mm - m.attachment_mm).normalized();
    const Eigen::Vector3d across = fibre.unitOrthogonal();
    for (int i = 0; i < 4000; ++i) {
      const double nudge = 1e-13 * std::ldexp(1.0, i % 20) * (i % 2 == 0 ? 1.0 : -1.0);
      const double angle =
          i % 3 == 0 ? m.zone_angle_rad + nudge : m.zone_angle_rad * std::abs(unit(rng));
      const double distance =
          i % 3 == 1 ? m.falloff_end_mm + nudge : m.falloff_end_mm * (1.2 * std::abs(unit(rng)));
      const Eigen::Vector3d direction = Eigen::AngleAxisd(unit(rng) * M_PI, fibre) *
                                        (std::cos(angle) * fibre + std::sin(angle) * across);
      const Eigen::Vector3d p = m.attachment_mm + distance * direction;
      const Eigen::Vector3d expected = WatersReference(m, p);
      ASSERT_EQ(field.Displacement(p), expected) << m.name << " point " << i;
      ASSERT_EQ(WatersDisplacement(m, p), expected) << m.name << " point " << i;
      if (i % 3 != 2 && expected != Eigen::Vector3d::Zero()) ++on_edge_inside;
    }
  }
  EXPECT_GT(on_edge_inside, 1000) << "the edges were not reached from inside";
}

TEST_F(DefaultFace, HappinessMovesTheMouthCornersUpAndOut) {
  for (DeformMode mode : kModes) {
    const DeformedFace neutral = deformer_->Deform(Zero(), mode);
    const DeformedFace happy =
        deformer_->Deform(NamedExpression(model_->muscles, "happiness"), mode);
    const int left = MarkerWithRole("mouth", "corner_left");
    const int right = MarkerWithRole("mouth", "corner_right");
    const Eigen::Vector3d dl = happy.marker_positions[left] - neutral.marker_positions[left];
    const Eigen::Vector3d dr = happy.marker_positions[right] - neutral.marker_positions[right];
    EXPECT_GT(dl.y(), 2.0);
    EXPECT_GT(dr.y(), 2.0);
    EXPECT_GT(dl.x(), 1.0);  // The subject's left is +x.
    EXPECT_LT(dr.x(), -1.0);
  }
}

TEST_F(DefaultFace, MouthOpenLowersTheLowerLipAndLeavesTheUpper) {
  Eigen::VectorXd c = Zero();
  c[MouthOpenIndex(model_->muscles)] = 1.0;
  for (DeformMode mode : kModes) {
    const DeformedFace neutral = deformer_->Deform(Zero(), mode);
    const DeformedFace open = deformer_->Deform(c, mode);
    for (const std::string side : {"left", "right"}) {
      const int lower = MarkerWithRole("mouth", "lower_" + side);
      const int upper = MarkerWithRole("mouth", "upper_" + side);
      EXPECT_LT(open.marker_positions[lower].y() - neutral.marker_positions[lower].y(), -10.0);
      EXPECT_LT((open.marker_positions[upper] - neutral.marker_positions[upper]).norm(), 0.01);
    }
    for (int i : model_->layout.Group("rigid")) {
      EXPECT_EQ(open.marker_positions[i], neutral.marker_positions[i]);
    }
  }
}

TEST_F(DefaultFace, EyelidClosureClosesEachEyeWithoutDiscsOverlapping) {
  for (const std::string side : {"left", "right"}) {
    const int upper = MarkerWithRole("eye_" + side, "upper_lid");
    const int lower = MarkerWithRole("eye_" + side, "lower_lid");
    Eigen::VectorXd c = Zero();
    c[side == "left" ? EyelidLeftIndex(model_->muscles) : EyelidRightIndex(model_->muscles)] = 1.0;
    for (DeformMode mode : kModes) {
      const DeformedFace neutral = deformer_->Deform(Zero(), mode);
      const DeformedFace closed = deformer_->Deform(c, mode);
      const double d0 = (neutral.marker_positions[upper] - neutral.marker_positions[lower]).norm();
      const double d1 = (closed.marker_positions[upper] - closed.marker_positions[lower]).norm();
      EXPECT_LT(d1, 0.5 * d0);  // Closed by the paper's rule (< 0.6 d_e), with margin.
      const double radii = 0.5 * (model_->layout.markers[upper].diameter_mm +
                                  model_->layout.markers[lower].diameter_mm);
      EXPECT_GT(d1, radii);
    }
  }
}

TEST_F(DefaultFace, MarkersNeverOverlapInAnyNamedExpression) {
  const std::vector<Marker>& markers = model_->layout.markers;
  for (const std::string& name : ExpressionNames()) {
    for (DeformMode mode : kModes) {
      const DeformedFace face = deformer_->Deform(NamedExpression(model_->muscles, name), mode);
      for (size_t i = 0; i < markers.size(); ++i) {
        for (size_t k = i + 1; k < markers.size(); ++k) {
          const double distance = (face.marker_positions[i] - face.marker_positions[k]).norm();
          EXPECT_GT(distance, 0.5 * (markers[i].diameter_mm + markers[k].diameter_mm))
              << name << ": " << markers[i].name << " and " << markers[k].name;
        }
      }
      for (const Eigen::Vector3d& n : face.marker_normals) EXPECT_NEAR(n.norm(), 1.0, 1e-9);
    }
  }
}

TEST_F(DefaultFace, NoTriangleFlipsWithinTheBounds) {
  const Eigen::VectorXd lower = ContractionLowerBounds(model_->muscles);
  const Eigen::VectorXd upper = ContractionUpperBounds(model_->muscles);
  for (DeformMode mode : kModes) {
    for (int j = 0; j < lower.size(); ++j) {
      for (double bound : {lower[j], upper[j]}) {
        Eigen::VectorXd c = Zero();
        c[j] = bound;
        EXPECT_EQ(Flips(deformer_->DeformVertices(c, mode)), 0)
            << ContractionNames(model_->muscles)[j] << " = " << bound;
      }
    }
    EXPECT_EQ(Flips(deformer_->DeformVertices(upper, mode)), 0) << "all at the upper bound";
    std::mt19937 random(11);
    for (int trial = 0; trial < 12; ++trial) {
      Eigen::VectorXd c(lower.size());
      for (int j = 0; j < c.size(); ++j) {
        c[j] = std::uniform_real_distribution<double>(lower[j], upper[j])(random);
      }
      EXPECT_EQ(Flips(deformer_->DeformVertices(c, mode)), 0) << c.transpose();
    }
  }
}

TEST_F(DefaultFace, MarkerBasisHasFullColumnRankAndMatchesDeformation) {
  const Eigen::MatrixXd basis = MarkerBasis(*model_);
  ASSERT_EQ(basis.rows(), 3 * static_cast<int>(model_->layout.markers.size()));
  ASSERT_EQ(basis.cols(), static_cast<int>(model_->muscles.muscles.size()) + 1);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(basis);
  EXPECT_EQ(svd.rank(), basis.cols());
  const double condition = ConditionNumber(basis);
  EXPECT_LT(condition, 300.0);
  EXPECT_NEAR(condition, svd.singularValues()(0) / svd.singularValues()(basis.cols() - 1), 1e-9);
  // g = M c for the linear mode (Eq. 5).
  Eigen::VectorXd c = NamedExpression(model_->muscles, "surprise");
  c[EyelidLeftIndex(model_->muscles)] = 0.0;
  c[EyelidRightIndex(model_->muscles)] = 0.0;
  const DeformedFace neutral = deformer_->Deform(Zero(), DeformMode::kLinear);
  const DeformedFace face = deformer_->Deform(c, DeformMode::kLinear);
  const Eigen::VectorXd g = basis * c.head(basis.cols());
  for (size_t i = 0; i < model_->layout.markers.size(); ++i) {
    EXPECT_LT((face.marker_positions[i] - neutral.marker_positions[i] - g.segment<3>(3 * i)).norm(),
              1e-9);
  }
}

// The markers alone, deformed on their triangles' vertices only, land where the whole mesh's
// deformation puts them, in both modes and with every part of the rig acting.
TEST_F(DefaultFace, DeformMarkersEqualsTheWholeDeformation) {
  const Eigen::VectorXd lower = ContractionLowerBounds(model_->muscles);
  const Eigen::VectorXd upper = ContractionUpperBounds(model_->muscles);
  std::mt19937 random(5);
  for (DeformMode mode : kModes) {
    for (int trial = 0; trial < 4; ++trial) {
      Eigen::VectorXd c(lower.size());
      for (int j = 0; j < c.size(); ++j) {
        c[j] = std::uniform_real_distribution<double>(lower[j], upper[j])(random);
      }
      const DeformedFace face = deformer_->Deform(c, mode);
      const std::vector<Eigen::Vector3d> markers = deformer_->DeformMarkers(c, mode);
      ASSERT_EQ(markers.size(), face.marker_positions.size());
      const DeformedFace neutral = deformer_->Deform(Zero(), mode);
      double moved = 0;
      for (size_t m = 0; m < markers.size(); ++m) {
        EXPECT_LT((markers[m] - face.marker_positions[m]).norm(), 1e-12)
            << model_->layout.markers[m].name;
        moved = std::max(moved, (markers[m] - neutral.marker_positions[m]).norm());
      }
      EXPECT_GT(moved, 3.0) << "the contractions move the markers";
    }
  }
  EXPECT_THROW(deformer_->DeformMarkers(Eigen::VectorXd::Zero(3), DeformMode::kLinear), Error);
}

// A muscle the markers cannot see cannot be solved for (NOTES.md 5.1): each muscle moves some
// marker by at least 60% of the most it moves any point of the skin. (Labii nasi's insertion
// once lay 20 mm inside the head, so that its zone met the skin beside the mouth only at the
// edge of its cone: it moved the lip's inside 5 mm and no marker more than 1 mm.)
TEST_F(DefaultFace, EveryMuscleMovesAMarkerAsFarAsItMovesTheSkin) {
  const std::vector<std::string> names = ContractionNames(model_->muscles);
  const DeformedFace neutral = deformer_->Deform(Zero(), DeformMode::kLinear);
  for (size_t j = 0; j < model_->muscles.muscles.size(); ++j) {
    Eigen::VectorXd c = Zero();
    c[static_cast<int>(j)] = 1.0;
    const DeformedFace face = deformer_->Deform(c, DeformMode::kLinear);
    double skin = 0, marker = 0;
    for (size_t v = 0; v < face.vertices.size(); ++v) {
      // The outer skin only: the mouth's inside faces away from the cameras.
      if (neutral.vertex_normals[v].z() <= 0.3) continue;
      skin = std::max(skin, (face.vertices[v] - neutral.vertices[v]).norm());
    }
    for (size_t m = 0; m < face.marker_positions.size(); ++m) {
      marker = std::max(marker, (face.marker_positions[m] - neutral.marker_positions[m]).norm());
    }
    EXPECT_GE(marker, 0.6 * skin) << names[j] << ": skin " << skin << " mm, marker " << marker;
    EXPECT_GT(marker, 2.0) << names[j];
  }
}

TEST_F(DefaultFace, ContractionNamesAndBoundsFollowTheRig) {
  const std::vector<std::string> names = ContractionNames(model_->muscles);
  ASSERT_EQ(static_cast<int>(names.size()), ContractionCount(model_->muscles));
  EXPECT_EQ(names[MouthOpenIndex(model_->muscles)], "mouth_open");
  EXPECT_EQ(names[EyelidLeftIndex(model_->muscles)], "eyelid_left");
  EXPECT_EQ(names[EyelidRightIndex(model_->muscles)], "eyelid_right");
  const Eigen::VectorXd lower = ContractionLowerBounds(model_->muscles);
  EXPECT_EQ(lower[0], -0.25);
  EXPECT_EQ(lower[MouthOpenIndex(model_->muscles)], -0.01);
  EXPECT_EQ(lower[EyelidLeftIndex(model_->muscles)], 0.0);
  EXPECT_THROW(deformer_->Deform(Eigen::VectorXd::Zero(3), DeformMode::kLinear), Error);
}

}  // namespace
}  // namespace facecap
