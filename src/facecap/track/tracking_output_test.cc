#include "facecap/track/tracking_output.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "facecap/io/csv.h"
#include "facecap/track/synthetic_take.h"

namespace facecap {
namespace {

class TrackingOutputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("facecap_tracking_output_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    layout_ = MakeTestTemplate();
    TakeScript script;
    script.rig_from_face = [](int f) { return HeadPose(f, 0, 0, {static_cast<double>(f), 0, 0}); };
    script.expression = [](int f) { return TestExpression{0, 0, 0, f == 4 ? 0.9 : 0.0, 0}; };
    const int nose = layout_.IndexOf("nose_tip");
    script.hidden = [=](int m, int f) { return (f == 0 && m % 2 == 0) || (f == 3 && m == nose); };
    Tracker tracker(layout_);
    for (int f = 0; f < 6; ++f) {
      frames_.push_back(
          tracker.Track(f, f / 30.0, MakeScriptedFrame(layout_, script, f).points_in_rig));
    }
    summary_ = tracker.summary();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path dir_;
  MarkerTemplate layout_;
  std::vector<TrackedFrame> frames_;
  TrackingSummary summary_;
};

TEST_F(TrackingOutputTest, FilesHoldWhatTheTrackerGave) {
  ASSERT_FALSE(frames_[0].labelled);  // Half the markers hidden: the initial stage waits.
  ASSERT_TRUE(frames_[1].labelled);
  WriteMarkersCsv(dir_ / "markers.csv", layout_, frames_);
  WriteHeadPoseCsv(dir_ / "head_pose.csv", frames_);
  WriteEyesCsv(dir_ / "eyes.csv", frames_);

  const CsvTable markers = ReadCsv(dir_ / "markers.csv");
  EXPECT_EQ(markers.header, (std::vector<std::string>{"frame", "time_s", "marker", "x_mm", "y_mm",
                                                      "z_mm", "status"}));
  ASSERT_EQ(markers.rows.size(), 5u * 50 - 1);  // Frames 1-5, the nose tip missing once.
  for (size_t row = 0; row < markers.rows.size(); ++row) {
    const int frame = static_cast<int>(markers.Integer(row, 0));
    const int m = layout_.IndexOf(markers.Text(row, 2));
    ASSERT_GE(m, 0);
    const TrackedMarker& marker = frames_[frame].markers[m];
    EXPECT_EQ(markers.Number(row, 3), marker.position_in_rig.x());
    EXPECT_EQ(markers.Number(row, 5), marker.position_in_rig.z());
    EXPECT_EQ(markers.Text(row, 6), TrackedMarkerStateName(marker.state));
  }

  const CsvTable poses = ReadCsv(dir_ / "head_pose.csv");
  ASSERT_EQ(poses.rows.size(), 5u);
  EXPECT_EQ(poses.Column("case"), 8);
  for (size_t row = 0; row < poses.rows.size(); ++row) {
    const TrackedFrame& frame = frames_[row + 1];
    EXPECT_EQ(poses.Integer(row, 0), frame.frame);
    EXPECT_EQ(poses.Number(row, 2), frame.rig_from_face.RotationVector().x());
    EXPECT_EQ(poses.Number(row, 7), frame.rig_from_face.translation.z());
    EXPECT_EQ(poses.Integer(row, 8), static_cast<int>(frame.tracking_case));
  }
  EXPECT_EQ(poses.Integer(0, 8), 0);  // The initial stage.

  const CsvTable eyes = ReadCsv(dir_ / "eyes.csv");
  ASSERT_EQ(eyes.rows.size(), 5u);
  EXPECT_EQ(eyes.Text(3, eyes.Column("left_status")), "closed");  // Frame 4.
  EXPECT_EQ(eyes.Text(3, eyes.Column("right_status")), "open");
  EXPECT_NEAR(eyes.Number(3, eyes.Column("left_ratio")), 1.0 - 0.9 * 0.7, 0.02);
}

TEST_F(TrackingOutputTest, TrajectoriesAndSummary) {
  const MarkerTrajectories trajectories = ToMarkerTrajectories(layout_, frames_, 30.0);
  EXPECT_NO_THROW(trajectories.Check("tracked"));
  ASSERT_EQ(trajectories.frame_count(), 6);
  EXPECT_EQ(trajectories.labels[6], "nose_tip");
  for (int f = 0; f < 6; ++f) {
    for (int m = 0; m < 50; ++m) {
      const MarkerSample& sample = trajectories.samples[f][m];
      EXPECT_EQ(sample.valid, frames_[f].labelled && frames_[f].markers[m].valid());
      if (sample.valid) {
        EXPECT_EQ(sample.position_mm, frames_[f].markers[m].position_in_rig);
      }
    }
  }
  EXPECT_FALSE(trajectories.samples[3][6].valid);
  const nlohmann::json json = TrackingSummaryToJson(summary_);
  EXPECT_EQ(json["frames"], 6);
  EXPECT_EQ(json["discarded_frames"], 0);
  EXPECT_EQ(json["initial_frame"], 1);
  EXPECT_EQ(json["cases"]["1"], 4);
  EXPECT_EQ(json["cases"]["2"], 0);
  EXPECT_TRUE(json["recoveries"].contains("eye"));
  EXPECT_TRUE(json["recoveries"].contains("mouth"));
  EXPECT_EQ(json["samples"]["missing"], 1);
}

}  // namespace
}  // namespace facecap
