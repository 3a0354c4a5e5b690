#include "facecap/pipeline/expression_solver.h"

#include <gtest/gtest.h>

#include <memory>
#include <span>

#include "facecap/face/deformation.h"
#include "facecap/face/expressions.h"
#include "facecap/face/face_model.h"

namespace facecap {
namespace {

class ExpressionSolverTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { model_ = new FaceModel(DefaultFaceModel()); }
  static void TearDownTestSuite() { delete model_; }
  // The markers' displacements from neutral under `contractions`, deformed sequentially (as
  // the simulator does); `moved` (optional) gets their positions, `neutral` the neutral ones.
  static std::vector<Eigen::Vector3d> SequentialDisplacements(
      const Eigen::VectorXd& contractions, std::vector<Eigen::Vector3d>* moved = nullptr,
      std::vector<Eigen::Vector3d>* neutral = nullptr) {
    const FaceDeformer deformer(*model_);
    const std::vector<Eigen::Vector3d> at_rest =
        deformer.DeformMarkers(Eigen::VectorXd::Zero(contractions.size()), DeformMode::kSequential);
    const std::vector<Eigen::Vector3d> at =
        deformer.DeformMarkers(contractions, DeformMode::kSequential);
    std::vector<Eigen::Vector3d> displacements(at.size());
    for (size_t m = 0; m < at.size(); ++m) displacements[m] = at[m] - at_rest[m];
    if (moved != nullptr) *moved = at;
    if (neutral != nullptr) *neutral = at_rest;
    return displacements;
  }
  // The happiness expression with the lids open: the muscles alone, the lid markers at rest.
  static Eigen::VectorXd HappinessWithLidsOpen() {
    Eigen::VectorXd contractions = NamedExpression(model_->muscles, "happiness");
    contractions[EyelidLeftIndex(model_->muscles)] = 0.0;
    contractions[EyelidRightIndex(model_->muscles)] = 0.0;
    return contractions;
  }
  static FaceModel* model_;
};

FaceModel* ExpressionSolverTest::model_ = nullptr;

// g = M c exactly, with c inside the bounds: the solve gives c back, whichever markers are seen
// (the lid markers never count).
TEST_F(ExpressionSolverTest, RecoversContractionsOfTheLinearModel) {
  ExpressionSolverOptions options;
  options.deformation = DeformMode::kLinear;
  const ExpressionSolver solver(*model_, options);
  const Eigen::MatrixXd basis = MarkerBasis(*model_);
  Eigen::VectorXd truth(basis.cols());
  for (int j = 0; j < truth.size(); ++j) truth[j] = 0.05 + 0.9 * ((j * 37) % 17) / 17.0;
  truth[1] = -0.2;  // A negative contraction within the muscles' bound.
  const Eigen::VectorXd g = basis * truth;
  const int markers = solver.marker_count();
  std::vector<Eigen::Vector3d> displacements(markers);
  for (int m = 0; m < markers; ++m) displacements[m] = g.segment<3>(3 * m);
  std::unique_ptr<bool[]> seen(new bool[markers]);
  for (int m = 0; m < markers; ++m) seen[m] = true;
  const ExpressionFrame all = solver.Solve(displacements, {seen.get(), size_t(markers)}, {});
  ASSERT_TRUE(all.solve.ok()) << all.solve.message;
  EXPECT_LT((all.solve.contractions - truth).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT(all.solve.residual_rms_mm, 1e-8);
  // A few markers unseen and their displacements garbage: they must be dropped. (Not the outer
  // brow markers: frontalis_outer moves little else, and without one the solve is anchored.)
  for (int m : {3, 30, 44}) {
    seen[m] = false;
    displacements[m] = Eigen::Vector3d(50, -50, 50);
  }
  const ExpressionFrame some = solver.Solve(displacements, {seen.get(), size_t(markers)}, {});
  ASSERT_TRUE(some.solve.ok());
  EXPECT_FALSE(some.solve.anchored) << "every muscle is still determined";
  EXPECT_LT((some.solve.contractions - truth).cwiseAbs().maxCoeff(), 1e-8);
  // The full vector holds the solve, and NaN for the eyelids when no ratio is known.
  ASSERT_EQ(some.contractions.size(), ContractionCount(model_->muscles));
  EXPECT_TRUE(std::isnan(some.contractions[EyelidLeftIndex(model_->muscles)]));
  EXPECT_DOUBLE_EQ(some.contractions[MouthOpenIndex(model_->muscles)],
                   some.solve.contractions[MouthOpenIndex(model_->muscles)]);
}

// Markers of the sequential model (as the simulator deforms): the linear solve alone misreads
// the muscles acting together; the sequential fit gives them back, with the markers the lids
// move (the eyelids act last) and some markers unseen.
TEST_F(ExpressionSolverTest, FitsTheSequentialModelWhereTheLinearSolveMisses) {
  Eigen::VectorXd truth = Eigen::VectorXd::Zero(ContractionCount(model_->muscles));
  const std::vector<std::string> names = ContractionNames(model_->muscles);
  for (size_t j = 0; j < names.size(); ++j) {
    if (names[j].rfind("zygomatic_major", 0) == 0) truth[j] = 0.8;
    if (names[j].rfind("frontalis_inner", 0) == 0) truth[j] = 0.6;
    if (names[j].rfind("lateral_corrugator", 0) == 0) truth[j] = 0.5;
    if (names[j].rfind("labii_nasi", 0) == 0) truth[j] = 0.3;
  }
  truth[MouthOpenIndex(model_->muscles)] = 0.5;
  truth[EyelidLeftIndex(model_->muscles)] = 0.7;
  std::vector<Eigen::Vector3d> moved, neutral;
  const std::vector<Eigen::Vector3d> displacements =
      SequentialDisplacements(truth, &moved, &neutral);
  const int markers = static_cast<int>(moved.size());
  std::unique_ptr<bool[]> seen(new bool[markers]);
  for (int m = 0; m < markers; ++m) seen[m] = m != 3 && m != 30;
  const int upper = *model_->layout.Find("eye_left_upper_lid");
  const int lower = *model_->layout.Find("eye_left_lower_lid");
  const std::array<std::optional<double>, 2> ratios = {
      (moved[upper] - moved[lower]).norm() / (neutral[upper] - neutral[lower]).norm(),
      std::nullopt};
  const int n = MouthOpenIndex(model_->muscles) + 1;

  ExpressionSolverOptions linear_options;
  linear_options.deformation = DeformMode::kLinear;
  const ExpressionFrame linear = ExpressionSolver(*model_, linear_options)
                                     .Solve(displacements, {seen.get(), size_t(markers)}, ratios);
  ASSERT_TRUE(linear.solve.ok());
  EXPECT_GT((linear.solve.contractions - truth.head(n)).cwiseAbs().maxCoeff(), 0.05)
      << "the models differ enough for the test to tell them apart";

  const ExpressionFrame sequential =
      ExpressionSolver(*model_).Solve(displacements, {seen.get(), size_t(markers)}, ratios);
  ASSERT_TRUE(sequential.solve.ok());
  EXPECT_GT(sequential.sequential_steps, 1);
  // To about the step tolerance (1e-3), far below what marker noise makes of a contraction.
  EXPECT_LT((sequential.solve.contractions - truth.head(n)).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT(sequential.solve.residual_rms_mm, 1e-3);
  EXPECT_GT(linear.solve.residual_rms_mm, 0.1) << "residual_rms_mm is of the model fitted";
  EXPECT_NEAR(sequential.contractions[EyelidLeftIndex(model_->muscles)], 0.7, 0.01);
}

// The strongest named expressions bend the sequential model most: the chord steps alone crawl
// there (fear: 9 steps) and stop short (surprise: 5e-3 off, its steps changing by less than
// the tolerance); with the mixing every one is within the tolerance in at most 7.
TEST_F(ExpressionSolverTest, FitsTheStrongestExpressionsWithinTheStepTolerance) {
  const ExpressionSolver solver(*model_);
  const int markers = solver.marker_count();
  std::unique_ptr<bool[]> seen(new bool[markers]);
  for (int m = 0; m < markers; ++m) seen[m] = true;
  const int n = MouthOpenIndex(model_->muscles) + 1;
  for (const std::string& name : ExpressionNames()) {
    const Eigen::VectorXd truth = NamedExpression(model_->muscles, name);
    const ExpressionFrame frame =
        solver.Solve(SequentialDisplacements(truth), {seen.get(), size_t(markers)}, {});
    ASSERT_TRUE(frame.solve.ok()) << name;
    EXPECT_LT((frame.solve.contractions - truth.head(n)).cwiseAbs().maxCoeff(), 1e-3) << name;
    EXPECT_LE(frame.sequential_steps, 7) << name;
  }
}

// The next frame, a little further into the expression, starts from this frame's fit: the same
// contractions as a solve from scratch, in fewer steps, on the same weighing while the same
// markers are seen.
TEST_F(ExpressionSolverTest, StartsFromTheLastFramesFit) {
  const std::vector<std::string> names = ContractionNames(model_->muscles);
  Eigen::VectorXd first = Eigen::VectorXd::Zero(ContractionCount(model_->muscles));
  for (size_t j = 0; j < names.size(); ++j) {
    if (names[j].rfind("zygomatic_major", 0) == 0) first[j] = 0.7;
    if (names[j].rfind("labii_nasi", 0) == 0) first[j] = 0.3;
  }
  first[MouthOpenIndex(model_->muscles)] = 0.4;
  Eigen::VectorXd second = first;
  for (size_t j = 0; j < names.size(); ++j) {
    if (names[j].rfind("zygomatic_major", 0) == 0) second[j] += 0.03;
  }
  second[MouthOpenIndex(model_->muscles)] += 0.02;
  const int n = MouthOpenIndex(model_->muscles) + 1;
  const ExpressionSolver solver(*model_);
  const int markers = solver.marker_count();
  std::unique_ptr<bool[]> seen(new bool[markers]);
  for (int m = 0; m < markers; ++m) seen[m] = true;
  const std::span<const bool> all(seen.get(), size_t(markers));

  const ExpressionFrame last = solver.Solve(SequentialDisplacements(first), all, {});
  ASSERT_TRUE(last.solve.ok());
  const std::vector<Eigen::Vector3d> displacements = SequentialDisplacements(second);
  const ExpressionFrame cold = solver.Solve(displacements, all, {});
  const ExpressionFrame warm = solver.Solve(displacements, all, {}, &last);
  ASSERT_TRUE(cold.solve.ok() && warm.solve.ok());
  EXPECT_LT((warm.solve.contractions - second.head(n)).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT((warm.solve.contractions - cold.solve.contractions).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT(warm.sequential_steps, cold.sequential_steps);
  EXPECT_EQ(warm.weighed.get(), last.weighed.get()) << "the same markers: the same weighing";
  EXPECT_NE(cold.weighed.get(), last.weighed.get());

  // A marker hidden: a weighing of its own, without that marker, and the same contractions.
  seen[30] = false;
  const ExpressionFrame hidden = solver.Solve(displacements, all, {}, &warm);
  ASSERT_TRUE(hidden.solve.ok());
  ASSERT_NE(hidden.weighed.get(), warm.weighed.get());
  EXPECT_FALSE(hidden.weighed->marker_seen[30]);
  EXPECT_EQ(hidden.weighed->markers_seen, warm.weighed->markers_seen - 1);
  EXPECT_LT((hidden.solve.contractions - second.head(n)).cwiseAbs().maxCoeff(), 1e-3);
}

// One marker 4 mm off (a misplaced point): the fit leaves it out and gives the contractions
// back; kept in (no outlier limit), it pulls them off.
TEST_F(ExpressionSolverTest, LeavesOutAMarkerTheFaceCannotExplain) {
  const Eigen::VectorXd truth = HappinessWithLidsOpen();
  std::vector<Eigen::Vector3d> displacements = SequentialDisplacements(truth);
  const int markers = static_cast<int>(displacements.size());
  const int misplaced = *model_->layout.Find("nasolabial_lower_right");
  displacements[misplaced] += Eigen::Vector3d(2.0, -3.0, 2.0);
  std::unique_ptr<bool[]> seen(new bool[markers]);
  for (int m = 0; m < markers; ++m) seen[m] = true;
  const int n = MouthOpenIndex(model_->muscles) + 1;

  const ExpressionFrame fit =
      ExpressionSolver(*model_).Solve(displacements, {seen.get(), size_t(markers)}, {});
  ASSERT_TRUE(fit.solve.ok());
  EXPECT_EQ(fit.outlier_markers, std::vector<int>{misplaced});
  // 4.1 mm off the fitted face, which explains the rest.
  EXPECT_EQ(MarkersFarFromTheFit(fit, displacements, 4.0), std::vector<int>{misplaced});
  EXPECT_TRUE(MarkersFarFromTheFit(fit, displacements, 4.2).empty());
  EXPECT_EQ(fit.solve.markers_seen, markers - 4 - 1) << "the four lids and the misplaced marker";
  EXPECT_LT((fit.solve.contractions - truth.head(n)).cwiseAbs().maxCoeff(), 1e-3);

  ExpressionSolverOptions keep_all;
  keep_all.max_outlier_markers = 0;
  const ExpressionFrame pulled =
      ExpressionSolver(*model_, keep_all).Solve(displacements, {seen.get(), size_t(markers)}, {});
  ASSERT_TRUE(pulled.solve.ok());
  EXPECT_TRUE(pulled.outlier_markers.empty());
  EXPECT_GT((pulled.solve.contractions - truth.head(n)).cwiseAbs().maxCoeff(), 0.05);
}

// A marker of a two-view point 2 mm off the face the others fit is flagged, as given; a lid
// (not fitted) never is; where the face is beyond the model (more markers off than the fit may
// leave out, so that it misses one it was made for), none is.
TEST_F(ExpressionSolverTest, FlagsAnUncheckedMarkerOffAFaithfulFit) {
  const Eigen::VectorXd truth = HappinessWithLidsOpen();
  std::vector<Eigen::Vector3d> displacements = SequentialDisplacements(truth);
  const int markers = static_cast<int>(displacements.size());
  const int misplaced = *model_->layout.Find("mouth_lower_right");
  const int lid = *model_->layout.Find("eye_left_lower_lid");
  displacements[misplaced] += Eigen::Vector3d(0.0, 1.2, 1.6);  // 2 mm.
  displacements[lid] += Eigen::Vector3d(0.0, 3.0, 0.0);
  std::unique_ptr<bool[]> seen(new bool[markers]);
  for (int m = 0; m < markers; ++m) seen[m] = m != misplaced;  // A weak pair: not fitted.
  std::vector<char> unchecked(markers, 0);
  unchecked[misplaced] = 1;
  unchecked[lid] = 1;
  const ExpressionSolver solver(*model_);
  const ExpressionFrame fit = solver.Solve(displacements, {seen.get(), size_t(markers)}, {});
  ASSERT_TRUE(fit.solve.ok());
  EXPECT_TRUE(fit.outlier_markers.empty());
  EXPECT_EQ(solver.UncheckedMarkersOffTheFit(fit, displacements, unchecked, 1.5),
            std::vector<int>{misplaced});
  EXPECT_TRUE(solver.UncheckedMarkersOffTheFit(fit, displacements, unchecked, 2.1).empty());
  std::vector<char> none(markers, 0);
  EXPECT_TRUE(solver.UncheckedMarkersOffTheFit(fit, displacements, none, 1.5).empty());

  // Five fitted markers 3 mm off: more than max_outlier_markers (3), so the fit of them all
  // stands and misses them; the misplaced marker is not flagged on its word.
  std::vector<Eigen::Vector3d> beyond = displacements;
  for (const char* name : {"mouth_upper_left", "mouth_upper_right", "mouth_lower_left",
                           "mouth_corner_left", "mouth_corner_right"}) {
    beyond[*model_->layout.Find(name)] += Eigen::Vector3d(0.0, 3.0, 0.0);
  }
  const ExpressionFrame wide = solver.Solve(beyond, {seen.get(), size_t(markers)}, {});
  ASSERT_TRUE(wide.solve.ok());
  EXPECT_TRUE(wide.outlier_markers.empty());
  EXPECT_TRUE(solver.UncheckedMarkersOffTheFit(wide, beyond, unchecked, 1.5).empty());
}

// The eyelid closure read from the lid ratio inverts the sequential deformation.
TEST_F(ExpressionSolverTest, EyelidClosureInvertsTheLidRatio) {
  const ExpressionSolver solver(*model_);
  const int upper = *model_->layout.Find("eye_left_upper_lid");
  const int lower = *model_->layout.Find("eye_left_lower_lid");
  const auto ratio = [&](double closure) {
    Eigen::VectorXd c = Eigen::VectorXd::Zero(ContractionCount(model_->muscles));
    c[EyelidLeftIndex(model_->muscles)] = closure;
    const DeformedFace face = Deform(*model_, c, DeformMode::kSequential);
    const DeformedFace neutral =
        Deform(*model_, Eigen::VectorXd::Zero(c.size()), DeformMode::kSequential);
    return (face.marker_positions[upper] - face.marker_positions[lower]).norm() /
           (neutral.marker_positions[upper] - neutral.marker_positions[lower]).norm();
  };
  EXPECT_EQ(solver.EyelidClosure(0, 1.0), 0.0);
  for (double closure : {0.13, 0.5, 0.87}) {
    EXPECT_NEAR(solver.EyelidClosure(0, ratio(closure)), closure, 0.01) << closure;
  }
}

}  // namespace
}  // namespace facecap
