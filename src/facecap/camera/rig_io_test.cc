#include "facecap/camera/rig_io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <limits>
#include <opencv2/core.hpp>
#include <set>
#include <sstream>

#include "facecap/camera/standard_rigs.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {
namespace fs = std::filesystem;

fs::path TestDir() {
  const fs::path dir = fs::temp_directory_path() / ("facecap_rig_io_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

std::string ReadText(const fs::path& path) {
  std::ifstream stream(path);
  std::stringstream text;
  text << stream.rdbuf();
  return text.str();
}

// One camera's fields as they go into a file, so that a test can break exactly one.
struct CameraFields {
  std::string name = "cam";
  int image_width = 640;
  int image_height = 480;
  cv::Mat K = (cv::Mat_<double>(3, 3) << 1200, 0, 320, 0, 1200, 240, 0, 0, 1);
  cv::Mat dist = (cv::Mat_<double>(1, 5) << -0.1, 0.05, 0, 0, 0);
  cv::Mat R = cv::Mat::eye(3, 3, CV_64F);
  cv::Mat t = (cv::Mat_<double>(3, 1) << 0, 0, 0);
  std::set<std::string> omit;
};

fs::path WriteCameras(const std::string& file_name, const std::vector<CameraFields>& cameras) {
  const fs::path path = TestDir() / file_name;
  cv::FileStorage storage(path.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
  storage << "cameras"
          << "[";
  for (const CameraFields& fields : cameras) {
    storage << "{";
    auto put = [&](const std::string& key, const auto& value) {
      if (!fields.omit.contains(key)) storage << key << value;
    };
    put("name", fields.name);
    put("image_width", fields.image_width);
    put("image_height", fields.image_height);
    put("K", fields.K);
    put("dist", fields.dist);
    put("R", fields.R);
    put("t", fields.t);
    storage << "}";
  }
  storage << "]";
  return path;
}

std::vector<CameraFields> TwoGoodCameras() {
  CameraFields first, second;
  first.name = "left";
  second.name = "right";
  second.t = (cv::Mat_<double>(3, 1) << -400, 0, 0);
  return {first, second};
}

// Reading `path` fails with kBadInput and a message naming each of `expected_parts`.
void ExpectRejected(const fs::path& path, const std::vector<std::string>& expected_parts) {
  try {
    ReadRig(path);
    FAIL() << "expected " << path << " to be rejected";
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::kBadInput);
    const std::string message = error.what();
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
    for (const std::string& part : expected_parts) {
      EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
    }
  }
}

TEST(RigIo, WriteThenReadIsExact) {
  const Rig rig = MakeArcRig(4);
  const fs::path path = TestDir() / "rig.yaml";
  WriteRig(rig, path);
  const Rig read = ReadRig(path);
  ASSERT_EQ(read.size(), rig.size());
  for (int i = 0; i < rig.size(); ++i) {
    const Camera& a = rig.cameras[i];
    const Camera& b = read.cameras[i];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.image_width, b.image_width);
    EXPECT_EQ(a.image_height, b.image_height);
    EXPECT_EQ(a.fx, b.fx);
    EXPECT_EQ(a.fy, b.fy);
    EXPECT_EQ(a.cx, b.cx);
    EXPECT_EQ(a.cy, b.cy);
    EXPECT_EQ(a.distortion.ToArray(), b.distortion.ToArray());
    EXPECT_EQ(a.cam_from_rig.translation, b.cam_from_rig.translation);
    EXPECT_EQ(a.cam_from_rig.rotation, b.cam_from_rig.rotation);
  }
  // And the file itself survives read -> write byte for byte.
  const fs::path again = TestDir() / "rig_again.yaml";
  WriteRig(read, again);
  EXPECT_EQ(ReadText(path), ReadText(again));
}

TEST(RigIo, AWrittenFileLoadsWithOpenCvFileStorage) {
  const Rig rig = MakePaperRig();
  const fs::path path = TestDir() / "rig_cv.yaml";
  WriteRig(rig, path);
  cv::FileStorage storage(path.string(), cv::FileStorage::READ);
  ASSERT_TRUE(storage.isOpened());
  const cv::FileNode cameras = storage["cameras"];
  ASSERT_TRUE(cameras.isSeq());
  ASSERT_EQ(cameras.size(), 3u);
  cv::Mat k, dist, r, t;
  cameras[1]["K"] >> k;
  cameras[1]["dist"] >> dist;
  cameras[1]["R"] >> r;
  cameras[1]["t"] >> t;
  EXPECT_EQ(static_cast<std::string>(cameras[1]["name"]), "cam1");
  EXPECT_EQ(static_cast<int>(cameras[1]["image_width"]), 640);
  EXPECT_EQ(k.at<double>(0, 0), rig.cameras[1].fx);
  EXPECT_EQ(dist.rows, 1);
  EXPECT_EQ(dist.cols, 5);
  EXPECT_EQ(dist.at<double>(0), rig.cameras[1].distortion.k1);
  // x_cam = R x_rig + t: the camera centre maps to the origin.
  const Eigen::Vector3d center = rig.cameras[1].CenterInRig();
  const cv::Mat center_in_cam =
      r * (cv::Mat_<double>(3, 1) << center.x(), center.y(), center.z()) + t;
  EXPECT_LT(cv::norm(center_in_cam), 1e-9);
}

TEST(RigIo, AGoodHandWrittenFileReads) {
  const Rig rig = ReadRig(WriteCameras("good.yaml", TwoGoodCameras()));
  EXPECT_EQ(rig.size(), 2);
  EXPECT_NEAR(rig.BaselineMm(0, 1), 400, 1e-9);
  EXPECT_EQ(rig.cameras[0].distortion.k1, -0.1);
}

TEST(RigIo, RejectsAMissingFileAndAFileThatIsNotYaml) {
  ExpectRejected(TestDir() / "does_not_exist.yaml", {"no such rig file"});
  const fs::path not_yaml = TestDir() / "not_yaml.yaml";
  std::ofstream(not_yaml) << "{ this is [ not yaml: at all\n\x01\x02";
  ExpectRejected(not_yaml, {"YAML"});
  const fs::path no_cameras = TestDir() / "no_cameras.yaml";
  std::ofstream(no_cameras) << "%YAML:1.0\n---\nsomething: 3\n";
  ExpectRejected(no_cameras, {"'cameras'", "missing"});
}

TEST(RigIo, RejectsFewerThanTwoCameras) {
  std::vector<CameraFields> one = TwoGoodCameras();
  one.pop_back();
  ExpectRejected(WriteCameras("one.yaml", one), {"'cameras'", "at least two"});
}

TEST(RigIo, RejectsDuplicateNames) {
  std::vector<CameraFields> cameras = TwoGoodCameras();
  cameras[1].name = "left";
  ExpectRejected(WriteCameras("dup.yaml", cameras), {"camera 1 'left'", "'name'"});
}

TEST(RigIo, RejectsEachMissingField) {
  for (const std::string field : {"name", "image_width", "image_height", "K", "dist", "R", "t"}) {
    std::vector<CameraFields> cameras = TwoGoodCameras();
    cameras[1].omit.insert(field);
    const std::string camera = field == "name" ? "camera 1" : "camera 1 'right'";
    ExpectRejected(WriteCameras("missing_" + field + ".yaml", cameras),
                   {camera, "'" + field + "'", "missing"});
  }
}

TEST(RigIo, RejectsBadImageSize) {
  std::vector<CameraFields> cameras = TwoGoodCameras();
  cameras[1].image_width = 0;
  ExpectRejected(WriteCameras("width.yaml", cameras), {"'right'", "'image_width'", "> 0"});
  cameras = TwoGoodCameras();
  cameras[0].image_height = -5;
  ExpectRejected(WriteCameras("height.yaml", cameras), {"'left'", "'image_height'", "> 0"});
}

TEST(RigIo, RejectsBadFocalLengths) {
  std::vector<CameraFields> cameras = TwoGoodCameras();
  cameras[1].K.at<double>(0, 0) = -3;
  ExpectRejected(WriteCameras("fx.yaml", cameras), {"'right'", "'K'", "fx must be > 0"});
  cameras = TwoGoodCameras();
  cameras[1].K.at<double>(1, 1) = 0;
  ExpectRejected(WriteCameras("fy.yaml", cameras), {"'right'", "'K'", "fy must be > 0"});
}

TEST(RigIo, RejectsAPrincipalPointOutsideTheImage) {
  std::vector<CameraFields> cameras = TwoGoodCameras();
  cameras[0].K.at<double>(0, 2) = 700;
  ExpectRejected(WriteCameras("pp.yaml", cameras), {"'left'", "'K'", "principal point"});
}

TEST(RigIo, RejectsARotationThatIsNotOrthonormal) {
  std::vector<CameraFields> cameras = TwoGoodCameras();
  cameras[1].R.at<double>(0, 1) = 1e-3;
  ExpectRejected(WriteCameras("r_ortho.yaml", cameras), {"'right'", "'R'", "not a rotation"});
  cameras = TwoGoodCameras();
  cameras[1].R.at<double>(2, 2) = -1;  // A reflection: orthonormal, det -1.
  ExpectRejected(WriteCameras("r_det.yaml", cameras), {"'right'", "'R'", "det"});
}

TEST(RigIo, RejectsNumbersThatAreNotFinite) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    std::string field;
    std::function<void(CameraFields&)> spoil;
  };
  const std::vector<Case> cases = {
      {"K", [&](CameraFields& c) { c.K.at<double>(0, 2) = nan; }},
      {"dist", [&](CameraFields& c) { c.dist.at<double>(1) = inf; }},
      {"R", [&](CameraFields& c) { c.R.at<double>(1, 1) = nan; }},
      {"t", [&](CameraFields& c) { c.t.at<double>(2) = -inf; }},
  };
  for (const Case& c : cases) {
    std::vector<CameraFields> cameras = TwoGoodCameras();
    c.spoil(cameras[1]);
    ExpectRejected(WriteCameras("finite_" + c.field + ".yaml", cameras),
                   {"'right'", "'" + c.field + "'", "not finite"});
  }
}

TEST(RigIo, RejectsAMatrixOfTheWrongShape) {
  std::vector<CameraFields> cameras = TwoGoodCameras();
  cameras[0].K = cv::Mat::eye(2, 3, CV_64F);
  ExpectRejected(WriteCameras("k_shape.yaml", cameras), {"'left'", "'K'", "3x3"});
}

TEST(RigIo, WritingAnInvalidRigWritesNothing) {
  Rig rig = MakePaperRig();
  rig.cameras[2].fx = -1;
  const fs::path path = TestDir() / "invalid_out.yaml";
  fs::remove(path);
  EXPECT_THROW(WriteRig(rig, path), Error);
  EXPECT_FALSE(fs::exists(path));
}

}  // namespace
}  // namespace facecap
