#include "facecap/pipeline/evaluation.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "facecap/util/error.h"

namespace facecap {
namespace {

namespace fs = std::filesystem;

class EvaluationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("facecap_evaluation_test_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(root_ / "result");
    fs::create_directories(root_ / "truth");
  }
  void TearDown() override { fs::remove_all(root_); }
  void Write(const std::string& name, const std::string& text) const {
    std::ofstream(root_ / name) << text;
  }
  nlohmann::ordered_json Evaluate() const {
    return EvaluateResult(root_ / "result", root_ / "truth", {});
  }
  fs::path root_;
};

TEST_F(EvaluationTest, MarkerErrorsLabelsAndSwaps) {
  Write("truth/markers.csv",
        "frame,time_s,marker,x_mm,y_mm,z_mm\n"
        "0,0,a,0,0,800\n0,0,b,20,0,800\n0,0,c,40,0,800\n"
        "1,0.1,a,0,0,800\n1,0.1,b,20,0,800\n1,0.1,c,40,0,800\n");
  // Frame 0: a off by 1 mm (right), b off by 2 mm (wrong, no swap); frame 1: b and c swapped.
  Write("result/markers.csv",
        "frame,time_s,marker,x_mm,y_mm,z_mm,status\n"
        "0,0,a,1,0,800,measured\n0,0,b,20,2,800,measured\n"
        "1,0.1,b,40,0,800,measured\n1,0.1,c,20,0,800,measured\n");
  const nlohmann::ordered_json evaluation = Evaluate();
  EXPECT_EQ(evaluation["markers"]["samples"], 4);
  EXPECT_NEAR(evaluation["markers"]["rms_mm"].get<double>(),
              std::sqrt((1.0 + 4.0 + 400.0 + 400.0) / 4.0), 1e-12);
  EXPECT_DOUBLE_EQ(evaluation["markers"]["max_mm"].get<double>(), 20.0);
  EXPECT_DOUBLE_EQ(evaluation["labels"]["accuracy"].get<double>(), 0.25);
  EXPECT_EQ(evaluation["labels"]["identity_swaps"], 2);
}

TEST_F(EvaluationTest, PoseErrorsInDegreesAndMillimetres) {
  const double one_degree = M_PI / 180.0;
  Write("truth/head_pose.csv",
        "frame,time_s,rx,ry,rz,tx_mm,ty_mm,tz_mm\n0,0,0,0,0,0,0,800\n1,0.1,0.3,0,0,0,0,800\n");
  std::ostringstream result;
  result.precision(17);
  result << "frame,time_s,rx,ry,rz,tx_mm,ty_mm,tz_mm,case\n"
         << "0,0,0,0," << one_degree << ",3,4,800,0\n"
         << "1,0.1," << 0.3 + 3 * one_degree << ",0,0,0,0,800,1\n";
  Write("result/head_pose.csv", result.str());
  const nlohmann::ordered_json pose = Evaluate()["pose"];
  EXPECT_EQ(pose["frames"], 2);
  EXPECT_NEAR(pose["rotation_rms_deg"].get<double>(), std::sqrt((1.0 + 9.0) / 2.0), 1e-9);
  EXPECT_NEAR(pose["rotation_max_deg"].get<double>(), 3.0, 1e-9);
  EXPECT_NEAR(pose["translation_rms_mm"].get<double>(), std::sqrt(25.0 / 2.0), 1e-12);
}

TEST_F(EvaluationTest, MusclesApartFromMouthAndEyes) {
  Write("truth/muscles.csv",
        "frame,time_s,m1,m2,mouth_open,eyelid_left,eyelid_right\n"
        "0,0,0.5,0,0.1,0,0\n1,0.1,0.5,0.2,0.3,1,0\n");
  Write("result/muscles.csv",
        "frame,time_s,m1,m2,mouth_open,eyelid_left,eyelid_right,fit_residual_mm\n"
        "0,0,0.6,0,0.1,0,0,0.1\n1,0.1,0.5,0.5,0.2,nan,0,0.1\n");
  const nlohmann::ordered_json muscles = Evaluate()["muscles"];
  EXPECT_NEAR(muscles["rms"].get<double>(), std::sqrt((0.01 + 0.09) / 4.0), 1e-12);
  EXPECT_NEAR(muscles["mouth_open_rms"].get<double>(), std::sqrt(0.01 / 2.0), 1e-12);
  EXPECT_NEAR(muscles["per_contraction_rms"]["m1"].get<double>(), std::sqrt(0.01 / 2.0), 1e-12);
  // The unknown eyelid is left out, not counted as an error.
  EXPECT_NEAR(muscles["per_contraction_rms"]["eyelid_left"].get<double>(), 0.0, 1e-12);
}

TEST_F(EvaluationTest, EyeStatusAgreement) {
  Write("truth/eyes.csv",
        "frame,time_s,left_status,right_status,left_ratio,right_ratio\n"
        "0,0,open,open,1,1\n1,0.1,closed,open,0.2,1\n");
  Write("result/eyes.csv",
        "frame,time_s,left_status,right_status,left_ratio,right_ratio\n"
        "0,0,open,semi-open,1,0.7\n1,0.1,closed,unknown,0.2,nan\n");
  const nlohmann::ordered_json eyes = Evaluate()["eyes"];
  EXPECT_DOUBLE_EQ(eyes["agreement_percent"].get<double>(), 50.0);
  EXPECT_EQ(eyes["unknown_eye_frames"].get<int64_t>(), 1);
  EXPECT_NEAR(eyes["agreement_where_known_percent"].get<double>(), 200.0 / 3.0, 1e-12);
}

TEST_F(EvaluationTest, ReacquisitionCountsReturnsIntoTwoViewsAndTheFirstRightLabel) {
  // Frames 0-9, three cameras. Views per frame:
  //   a: 2 2 2 1 1 2 2 2 2 2  back at 5, labelled right from 7 (delay 2);
  //   b: 3 3 0 0 2 2 2 2 2 2  back at 4, labelled 3 mm off at 4-5, right at 8 only (delay 4);
  //   c: 0 0 0 0 2 2 2 2 2 2  first seen at 4: an acquisition, not a return;
  //   d: 2 2 2 2 0 2 0 0 0 0  back at 5 for that frame only, never labelled then.
  const std::map<std::string, std::string> views = {
      {"a", "2221122222"}, {"b", "3300222222"}, {"c", "0000222222"}, {"d", "2222020000"}};
  std::ostringstream visibility, truth, result;
  visibility << "frame,camera,marker,visible,visible_fraction,u_px,v_px,view_angle_deg\n";
  truth << "frame,time_s,marker,x_mm,y_mm,z_mm\n";
  result << "frame,time_s,marker,x_mm,y_mm,z_mm,status\n";
  for (int f = 0; f < 10; ++f) {
    int x = 0;
    for (const auto& [name, counts] : views) {
      for (int camera = 0; camera < 3; ++camera) {
        visibility << f << ',' << camera << ',' << name << ',' << (camera < counts[f] - '0')
                   << ",1,0,0,0\n";
      }
      truth << f << ",0," << name << ',' << x << ",0,800\n";
      const bool seen = counts[f] >= '2';
      const bool right = (name == "a" && seen && (f < 3 || f >= 7)) ||
                         (name == "b" && (f < 2 || f == 8)) || (name == "d" && f < 4);
      if (right) result << f << ",0," << name << ',' << x << ",0,800,measured\n";
      if (name == "b" && (f == 4 || f == 5)) result << f << ",0,b," << x << ",3,800,measured\n";
      x += 20;
    }
  }
  Write("truth/visibility.csv", visibility.str());
  Write("truth/markers.csv", truth.str());
  Write("result/markers.csv", result.str());
  const nlohmann::ordered_json back = Evaluate()["reacquisition"];
  EXPECT_EQ(back["window_frames"], 3);
  EXPECT_EQ(back["returns"], 3);
  EXPECT_EQ(back["within_window"], 1);
  EXPECT_EQ(back["max_delay_frames_within"], 2);
  EXPECT_EQ(back["later"], 1);
  EXPECT_EQ(back["not_while_seen"], 1);
  EXPECT_NEAR(back["fraction"].get<double>(), 1.0 / 3.0, 1e-12);
  EXPECT_EQ(back["missed_markers"], (nlohmann::ordered_json{{"b", 1}, {"d", 1}}));
  // A window of two frames no longer holds a's return.
  EvaluationOptions options;
  options.reacquisition_window_frames = 2;
  const nlohmann::ordered_json narrow =
      EvaluateResult(root_ / "result", root_ / "truth", {}, options)["reacquisition"];
  EXPECT_EQ(narrow["within_window"], 0);
  EXPECT_EQ(narrow["later"], 2);
  options.reacquisition_window_frames = 0;
  EXPECT_THROW(EvaluateResult(root_ / "result", root_ / "truth", {}, options), Error);
}

TEST_F(EvaluationTest, NothingToCompareIsBadInput) {
  EXPECT_THROW(Evaluate(), Error);
  EXPECT_THROW(EvaluateResult(root_ / "missing", root_ / "truth", {}), Error);
}

}  // namespace
}  // namespace facecap
