// The image path: a checkerboard rendered through a known rig into PNG folders, then
// calibrated from the images (CalibrateCaptureFolder, and `facecap calibrate` for bad input).

#include "facecap/calib/capture_calibration.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "facecap/calib/synthetic_board_views.h"
#include "facecap/camera/rig_io.h"
#include "facecap/camera/standard_rigs.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

namespace fs = std::filesystem;

// A minimal renderer for this test: each pixel is split into 3 x 3 samples, each sample's
// viewing ray (Camera::PixelToNormalized, so with the lens distortion) is cut with the board
// plane and takes the colour of the square it hits; then a slight blur and Gaussian noise.
class CheckerboardRenderer {
 public:
  CheckerboardRenderer(const Camera& camera, const BoardSpec& board)
      : camera_(camera), board_(board) {
    for (int y = 0; y < camera.image_height; ++y) {
      for (int x = 0; x < camera.image_width; ++x) {
        for (int sy = -1; sy <= 1; ++sy) {
          for (int sx = -1; sx <= 1; ++sx) {
            rays_.push_back(camera.PixelToNormalized(Eigen::Vector2d(x + sx / 3.0, y + sy / 3.0))
                                .homogeneous());
          }
        }
      }
    }
  }

  cv::Mat Render(const Rigid3& rig_from_board, std::mt19937& random) const {
    const Rigid3 board_from_cam = (camera_.cam_from_rig * rig_from_board).Inverse();
    const double square = board_.square_mm;
    cv::Mat image(camera_.image_height, camera_.image_width, CV_32F);
    size_t ray = 0;
    for (int y = 0; y < camera_.image_height; ++y) {
      for (int x = 0; x < camera_.image_width; ++x) {
        float sum = 0;
        for (int sample = 0; sample < 9; ++sample, ++ray) {
          const Eigen::Vector3d direction = board_from_cam.rotation * rays_[ray];
          const double distance = -board_from_cam.translation.z() / direction.z();
          const Eigen::Vector2d on_board =
              (board_from_cam.translation + distance * direction).head<2>();
          // Squares span [-square, cols * square] x [-square, rows * square] around the inner
          // corners, inside a white margin one square wide, on a grey background.
          const double col = std::floor(on_board.x() / square) + 1;
          const double row = std::floor(on_board.y() / square) + 1;
          float value = 90;
          if (distance > 0 && col >= -1 && row >= -1 && col <= board_.cols + 1 &&
              row <= board_.rows + 1) {
            const bool inside = col >= 0 && row >= 0 && col <= board_.cols && row <= board_.rows;
            value = inside && static_cast<int>(col + row) % 2 == 0 ? 25 : 225;
          }
          sum += value;
        }
        image.at<float>(y, x) = sum / 9;
      }
    }
    cv::GaussianBlur(image, image, cv::Size(0, 0), 0.6);
    cv::Mat noise(image.size(), CV_32F);
    cv::theRNG().state = random();
    cv::randn(noise, 0, 1.5);
    const cv::Mat noisy = image + noise;
    cv::Mat image_8bit;
    noisy.convertTo(image_8bit, CV_8U);
    return image_8bit;
  }

 private:
  const Camera& camera_;
  const BoardSpec& board_;
  std::vector<Eigen::Vector3d> rays_;
};

fs::path TestDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("facecap_calib_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string ImageName(int view) {
  char name[16];
  std::snprintf(name, sizeof(name), "%03d.png", view);
  return name;
}

// Renders `views` board poses, each whole in every camera, into dir/cam0/000.png ...
std::vector<Rigid3> RenderCapture(const Rig& rig, const BoardSpec& board, int views,
                                  const fs::path& dir) {
  std::mt19937 random(11);
  const std::vector<Eigen::Vector3d> corners = BoardCornersInBoard(board);
  std::vector<Rigid3> poses;
  while (static_cast<int>(poses.size()) < views) {
    const Rigid3 pose =
        testing::RandomBoardPose(board, StandardRigTargetInRig(rig), random, 200, 200, 40);
    bool whole = true;
    for (const Camera& camera : rig.cameras) {
      whole = whole &&
              testing::ProjectBoard(camera, pose, corners, 0.0, random, board.CornerCount(), 40.0)
                  .has_value();
    }
    if (whole) poses.push_back(pose);
  }
  for (const Camera& camera : rig.cameras) {
    fs::create_directories(dir / camera.name);
    const CheckerboardRenderer renderer(camera, board);
    for (int t = 0; t < views; ++t) {
      cv::imwrite((dir / camera.name / ImageName(t)).string(), renderer.Render(poses[t], random));
    }
  }
  return poses;
}

struct Result {
  int exit_code;
  std::string output;
};

Result RunFacecap(const std::string& arguments) {
  const char* binary = std::getenv("FACECAP_BINARY");
  EXPECT_NE(binary, nullptr) << "FACECAP_BINARY is set by CTest";
  const std::string command = std::string(binary) + " " + arguments + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  std::string output;
  std::array<char, 4096> buffer;
  while (size_t n = std::fread(buffer.data(), 1, buffer.size(), pipe))
    output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

class CaptureCalibrationTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    rig_ = new Rig(MakePaperRig());
    board_ = new BoardSpec(ParseBoardSpec("checkerboard:9x6:30"));
    capture_ = new fs::path(TestDir("capture"));
    poses_ = new std::vector<Rigid3>(RenderCapture(*rig_, *board_, kViews, *capture_));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*capture_);
    delete rig_;
    delete board_;
    delete capture_;
    delete poses_;
  }

  // A copy of the first `views` images of every camera.
  static fs::path CopyCapture(const std::string& name, int views) {
    const fs::path dir = TestDir(name);
    for (const Camera& camera : rig_->cameras) {
      fs::create_directories(dir / camera.name);
      for (int t = 0; t < views; ++t) {
        fs::copy_file(*capture_ / camera.name / ImageName(t), dir / camera.name / ImageName(t));
      }
    }
    return dir;
  }

  static void Blank(const fs::path& image) {
    cv::imwrite(image.string(), cv::Mat(rig_->cameras[0].image_height, rig_->cameras[0].image_width,
                                        CV_8U, cv::Scalar(128)));
  }

  // Runs `facecap calibrate` on `dir`: bad input must exit 3 and write nothing.
  static std::string ExpectBadInput(const fs::path& dir) {
    const fs::path out = dir / "out" / "rig.yaml";
    const Result result = RunFacecap("calibrate " + dir.string() + " --board " +
                                     board_->ToString() + " --out " + out.string());
    EXPECT_EQ(result.exit_code, 3) << result.output;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_FALSE(fs::exists(out.parent_path() / "calibration_report.json"));
    return result.output;
  }

  static constexpr int kViews = 20;
  static Rig* rig_;
  static BoardSpec* board_;
  static fs::path* capture_;
  static std::vector<Rigid3>* poses_;
};

Rig* CaptureCalibrationTest::rig_ = nullptr;
BoardSpec* CaptureCalibrationTest::board_ = nullptr;
fs::path* CaptureCalibrationTest::capture_ = nullptr;
std::vector<Rigid3>* CaptureCalibrationTest::poses_ = nullptr;

// One run of `facecap calibrate` (CalibrateCaptureFolder inside) on the rendered images: the
// rig it writes is held against the rig rendered, the report against the rig.
TEST_F(CaptureCalibrationTest, CalibratesFromRenderedImages) {
  const fs::path out = TestDir("command_out") / "rig.yaml";
  const Result result = RunFacecap("calibrate " + capture_->string() + " --board " +
                                   board_->ToString() + " --out " + out.string());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("cam0-cam1  baseline"), std::string::npos) << result.output;
  const Rig rig = ReadRig(out);
  ASSERT_EQ(rig.size(), 3);
  std::ifstream report_file(out.parent_path() / "calibration_report.json");
  const nlohmann::json report = nlohmann::json::parse(report_file);

  double focal = 0, principal_point = 0, baseline = 0, rotation_deg = 0;
  for (int c = 0; c < rig_->size(); ++c) {
    const Camera& t = rig_->cameras[c];
    const Camera& e = rig.cameras[c];
    focal = std::max({focal, std::abs(e.fx / t.fx - 1), std::abs(e.fy / t.fy - 1)});
    principal_point = std::max(principal_point, Eigen::Vector2d(e.cx - t.cx, e.cy - t.cy).norm());
    const Eigen::Matrix3d difference =
        e.cam_from_rig.rotation * t.cam_from_rig.rotation.transpose();
    rotation_deg =
        std::max(rotation_deg, std::acos(std::clamp(0.5 * (difference.trace() - 1), -1.0, 1.0)) *
                                   180 / std::numbers::pi);
    for (int d = c + 1; d < rig_->size(); ++d) {
      baseline = std::max(baseline, std::abs(rig.BaselineMm(c, d) - rig_->BaselineMm(c, d)));
    }
    const nlohmann::json& camera = report["cameras"][c];
    EXPECT_EQ(camera["name"], t.name);
    // Steeply tilted boards near an image border are sometimes not found; nothing else may
    // cost a view.
    EXPECT_EQ(camera["views_used"].get<int>() + camera["views_rejected"].size(), kViews);
    EXPECT_GE(camera["views_used"].get<int>(), kViews - 4);
    for (const nlohmann::json& rejected : camera["views_rejected"]) {
      EXPECT_EQ(rejected["reason"], "board not found") << rejected["image"];
    }
    EXPECT_NEAR(camera["fx"].get<double>(), e.fx, 1e-9);
    EXPECT_EQ(camera["dist"].size(), 5u);
    ASSERT_EQ(camera["views"].size(), camera["views_used"].get<size_t>());
    for (const nlohmann::json& view : camera["views"]) {
      EXPECT_LE(view["rms_px"].get<double>(), view["max_px"].get<double>()) << view["image"];
      EXPECT_GT(view["corners"].get<int>(), 0) << view["image"];
    }
  }
  const double rms = report["rms_px"].get<double>();
  std::cout << "rendered images: focal " << 100 * focal << " %, principal point " << principal_point
            << " px, baseline " << baseline << " mm, rotation " << rotation_deg << " deg, rms "
            << rms << " px\n";
  // The renderer's sampling and the detector's bias add to the image noise: looser than issue
  // 6's figures, which are for the simulator's calibration preset.
  EXPECT_LT(focal, 0.005);
  EXPECT_LT(principal_point, 5.0);
  EXPECT_LT(baseline, 1.0);
  EXPECT_LT(rotation_deg, 0.3);
  EXPECT_LT(rms, 0.3);
  ASSERT_EQ(report["pairs"].size(), 3u);
  EXPECT_NEAR(report["pairs"][0]["baseline_mm"].get<double>(), rig.BaselineMm(0, 1), 1e-9);
  EXPECT_NEAR(report["pairs"][2]["axis_angle_deg"].get<double>(), rig.AxisAngleDeg(1, 2), 1e-9);
  fs::remove_all(out.parent_path());
}

TEST_F(CaptureCalibrationTest, DifferentImageCounts) {
  const fs::path dir = CopyCapture("counts", 6);
  fs::remove(dir / "cam1" / ImageName(5));
  const std::string output = ExpectBadInput(dir);
  EXPECT_NE(output.find("camera 'cam1'"), std::string::npos) << output;
  EXPECT_NE(output.find("has 5 images but camera 'cam0' has 6"), std::string::npos) << output;
  fs::remove_all(dir);
}

TEST_F(CaptureCalibrationTest, ImagesOfDifferentSizesInOneCamera) {
  const fs::path dir = CopyCapture("sizes", 6);
  const fs::path image = dir / "cam0" / ImageName(3);
  cv::Mat smaller;
  cv::resize(cv::imread(image.string()), smaller, cv::Size(320, 240));
  cv::imwrite(image.string(), smaller);
  const std::string output = ExpectBadInput(dir);
  EXPECT_NE(output.find("003.png: is 320x240 but"), std::string::npos) << output;
  fs::remove_all(dir);
}

TEST_F(CaptureCalibrationTest, BoardNeverFoundNamesTheImages) {
  const fs::path dir = CopyCapture("never_found", 6);
  for (int t = 0; t < 6; ++t) Blank(dir / "cam2" / ImageName(t));
  const std::string output = ExpectBadInput(dir);
  EXPECT_NE(output.find("camera 'cam2'"), std::string::npos) << output;
  EXPECT_NE(output.find("never found"), std::string::npos) << output;
  EXPECT_NE(output.find("cam2/000.png"), std::string::npos) << output;
  fs::remove_all(dir);
}

TEST_F(CaptureCalibrationTest, FewerThanFiveSharedViews) {
  const std::string output = ExpectBadInput(CopyCapture("few_shared", 4));
  EXPECT_NE(output.find("share only 4 views"), std::string::npos) << output;
}

TEST_F(CaptureCalibrationTest, CameraSharingNoViewIsNamed) {
  const fs::path dir = CopyCapture("no_shared", 12);
  for (int t = 0; t < 12; ++t) {
    if (t < 6) {
      Blank(dir / "cam2" / ImageName(t));
    } else {
      Blank(dir / "cam0" / ImageName(t));
      Blank(dir / "cam1" / ImageName(t));
    }
  }
  const std::string output = ExpectBadInput(dir);
  EXPECT_NE(output.find("camera 'cam2'"), std::string::npos) << output;
  EXPECT_NE(output.find("shares no view with any other camera"), std::string::npos) << output;
  fs::remove_all(dir);
}

TEST_F(CaptureCalibrationTest, BadBoardSpecAndMissingFolder) {
  Result result = RunFacecap("calibrate " + capture_->string() + " --board checkerboard:8x6:25");
  EXPECT_EQ(result.exit_code, 3) << result.output;
  EXPECT_NE(result.output.find("--board"), std::string::npos) << result.output;
  result = RunFacecap("calibrate /nonexistent/capture --board checkerboard:9x6:25");
  EXPECT_EQ(result.exit_code, 3) << result.output;
  EXPECT_NE(result.output.find("is not a folder"), std::string::npos) << result.output;
}

}  // namespace
}  // namespace facecap
