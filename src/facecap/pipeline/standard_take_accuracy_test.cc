// The figures of issues 8 and 9 on the whole standard take (facecap simulate --preset standard:
// 300 frame-sets, seed 1), through the facecap program as a user runs it: facecap track, then
// facecap evaluate against truth/. Half a minute on two cores: labelled slow, so that it is not
// run again under the sanitizers.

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

TEST(StandardTakeAccuracy, TrackingMeetsTheIssueFigures) {
  const fs::path dir =
      fs::temp_directory_path() / ("facecap_standard_take_" + std::to_string(::getpid()));
  const fs::path take = dir / "take", result = dir / "result";
  ASSERT_EQ(RunFacecap("simulate --preset standard --out " + take.string()), 0);
  ASSERT_EQ(RunFacecap("track " + take.string() + " --out " + result.string() + " --no-video"), 0);
  ASSERT_EQ(RunFacecap("evaluate " + result.string() + " " + (take / "truth").string()), 0);
  const nlohmann::json summary = ReadJson(result / "summary.json");
  const nlohmann::json evaluation = ReadJson(result / "evaluation.json");
  fs::remove_all(dir);

  // Issue 8: every label within 1.5 mm of its truth marker, no identity swap, no frame
  // discarded, the head pose within 0.1 deg and 0.2 mm RMS, the eye status right in 99% of
  // eye-frames.
  EXPECT_EQ(summary["frames"].get<int>(), 300);
  EXPECT_EQ(summary["discarded_frames"].get<int>(), 0);
  const nlohmann::json& labels = evaluation["labels"];
  EXPECT_GT(labels["samples"].get<int>(), 300 * 30) << "most markers are labelled every frame";
  EXPECT_EQ(labels["accuracy"].get<double>(), 1.0) << labels.dump();
  EXPECT_EQ(labels["identity_swaps"].get<int>(), 0);
  EXPECT_LE(evaluation["pose"]["rotation_rms_deg"].get<double>(), 0.1);
  EXPECT_LE(evaluation["pose"]["translation_rms_mm"].get<double>(), 0.2);
  EXPECT_GE(evaluation["eyes"]["agreement_percent"].get<double>(), 99.0);
  // Issue 9: muscle contractions within 0.03 RMS of truth, mouth opening within 0.02.
  EXPECT_LE(evaluation["muscles"]["rms"].get<double>(), 0.03);
  EXPECT_LE(evaluation["muscles"]["mouth_open_rms"].get<double>(), 0.02);
}

}  // namespace
}  // namespace facecap
