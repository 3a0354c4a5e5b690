// The figures of issues 8 and 9 on whole simulated takes (300 frame-sets), through the facecap
// program as a user runs it: facecap simulate, facecap track, then facecap evaluate against
// truth/. A minute on two cores: labelled slow, so that it is not run again under the sanitizers.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace facecap {
namespace {

namespace fs = std::filesystem;

int RunFacecap(const std::string& arguments) {
  const char* binary = std::getenv("FACECAP_BINARY");
  const std::string command =
      std::string(binary ? binary : "facecap") + " " + arguments + " > /dev/null 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

nlohmann::json ReadJson(const fs::path& path) {
  std::ifstream stream(path);
  return nlohmann::json::parse(stream);
}

// A simulated take, tracked and evaluated: its summary.json and evaluation.json.
struct TrackedTake {
  nlohmann::json summary;
  nlohmann::json evaluation;
};

TrackedTake SimulateTrackEvaluate(const std::string& simulate_options) {
  const fs::path dir =
      fs::temp_directory_path() / ("facecap_simulated_take_" + std::to_string(::getpid()));
  const fs::path take = dir / "take", result = dir / "result";
  TrackedTake tracked;
  EXPECT_EQ(RunFacecap("simulate " + simulate_options + " --out " + take.string()), 0);
  EXPECT_EQ(RunFacecap("track " + take.string() + " --out " + result.string() + " --no-video"), 0);
  EXPECT_EQ(RunFacecap("evaluate " + result.string() + " " + (take / "truth").string()), 0);
  if (fs::exists(result / "evaluation.json")) {
    tracked.summary = ReadJson(result / "summary.json");
    tracked.evaluation = ReadJson(result / "evaluation.json");
  }
  fs::remove_all(dir);
  return tracked;
}

TEST(SimulatedTakeAccuracy, TrackingMeetsTheIssueFiguresOnTheStandardTake) {
  const TrackedTake tracked = SimulateTrackEvaluate("--preset standard");
  ASSERT_FALSE(tracked.evaluation.is_null());
  const nlohmann::json& summary = tracked.summary;
  const nlohmann::json& evaluation = tracked.evaluation;

  // Issue 8: every label within 1.5 mm of its truth marker, no identity swap, no frame
  // discarded, every marker found again within 3 frames of coming back into two cameras' view
  // (mouth_upper_right's return at frame 122 among them: hidden_marker_placement.h), the head
  // pose within 0.1 deg and 0.2 mm RMS, the eye status right in 99% of eye-frames.
  EXPECT_EQ(summary["frames"].get<int>(), 300);
  EXPECT_EQ(summary["discarded_frames"].get<int>(), 0);
  const nlohmann::json& labels = evaluation["labels"];
  EXPECT_GT(labels["samples"].get<int>(), 300 * 30) << "most markers are labelled every frame";
  EXPECT_EQ(labels["accuracy"].get<double>(), 1.0) << labels.dump();
  EXPECT_EQ(labels["identity_swaps"].get<int>(), 0);
  const nlohmann::json& returns = evaluation["reacquisition"];
  EXPECT_GT(returns["returns"].get<int>(), 0);
  EXPECT_EQ(returns["within_window"].get<int>(), returns["returns"].get<int>()) << returns.dump();
  EXPECT_LE(evaluation["pose"]["rotation_rms_deg"].get<double>(), 0.1);
  EXPECT_LE(evaluation["pose"]["translation_rms_mm"].get<double>(), 0.2);
  EXPECT_GE(evaluation["eyes"]["agreement_percent"].get<double>(), 99.0);
  // Issue 9: muscle contractions within 0.03 RMS of truth, mouth opening within 0.02.
  EXPECT_LE(evaluation["muscles"]["rms"].get<double>(), 0.03);
  EXPECT_LE(evaluation["muscles"]["mouth_open_rms"].get<double>(), 0.02);
}

// Issue 8's stress figures: at most 1% of the frames discarded, no identity swap, and each case
// and both recoveries exercised.
void ExpectIssue8StressFigures(const TrackedTake& tracked) {
  ASSERT_FALSE(tracked.evaluation.is_null());
  EXPECT_LE(tracked.summary["discarded_frames"].get<int>(), 3);
  EXPECT_EQ(tracked.evaluation["labels"]["identity_swaps"].get<int>(), 0)
      << tracked.evaluation["labels"].dump();
  for (const char* tracking_case : {"1", "2", "3"}) {
    EXPECT_GT(tracked.summary["cases"][tracking_case].get<int>(), 0) << "case " << tracking_case;
  }
  EXPECT_GT(tracked.summary["recoveries"]["eye"].get<int>(), 0);
  EXPECT_GT(tracked.summary["recoveries"]["mouth"].get<int>(), 0);
}

// The preset's own seed: Case 3 serves the blurred peak of the second fast turn (frame 157),
// where the statistic method's moments of every marker against every point were 50 deg off
// (AlignStatisticOverlapping takes those of the parts that can correspond).
TEST(SimulatedTakeAccuracy, StressTakeExercisesEveryCase) {
  ExpectIssue8StressFigures(SimulateTrackEvaluate("--preset stress"));
}

// Stress seed 14: every lip marker lost through the fast turn at frames 269-272 while the mouth
// closed from 20 to 8 mm, the upper lip's predictions fell on the lower lip's points, and the
// lips took each other's points at frame 273 (3 swapped samples) until the tracker came to check
// the mouth's winding and the lips' order up and down (track/mouth_winding.h).
TEST(SimulatedTakeAccuracy, StressSeed14KeepsEveryIdentity) {
  ExpectIssue8StressFigures(SimulateTrackEvaluate("--preset stress --seed 14"));
}

}  // namespace
}  // namespace facecap
