#include "facecap/io/c3d.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cstring>
#include <fstream>
#include <random>

#include "facecap/util/error.h"

namespace facecap {
namespace {
namespace fs = std::filesystem;

fs::path TestPath(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("facecap_c3d_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

std::vector<uint8_t> ReadBytes(const fs::path& path) {
  std::ifstream stream(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(stream), std::istreambuf_iterator<char>()};
}

MarkerTrajectories RandomTrajectories(int frames, int markers, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> coordinate(-300, 900), residual(0.02, 2.0);
  std::bernoulli_distribution missing(0.1), filled(0.05);
  MarkerTrajectories trajectories;
  trajectories.rate_hz = 30;
  for (int m = 0; m < markers; ++m) trajectories.labels.push_back("marker_" + std::to_string(m));
  trajectories.labels[0] = "brow_left_inner";
  for (int f = 0; f < frames; ++f) {
    std::vector<MarkerSample> row(markers);
    for (MarkerSample& sample : row) {
      sample.valid = !missing(rng);
      sample.position_mm = Eigen::Vector3d(coordinate(rng), coordinate(rng), coordinate(rng));
      if (filled(rng)) {
        sample.status = MarkerStatus::kFilled;
      } else {
        sample.residual_mm = residual(rng);
      }
    }
    trajectories.samples.push_back(row);
  }
  return trajectories;
}

TEST(C3d, WriteThenReadKeepsEveryValueAtFloatPrecision) {
  const MarkerTrajectories written = RandomTrajectories(40, 50, 1);
  const fs::path path = TestPath("round_trip.c3d");
  WriteC3d(written, path);
  const MarkerTrajectories read = ReadC3d(path);
  ASSERT_EQ(read.labels, written.labels);
  EXPECT_EQ(read.rate_hz, 30);
  ASSERT_EQ(read.frame_count(), 40);
  for (int f = 0; f < 40; ++f) {
    for (int m = 0; m < 50; ++m) {
      const MarkerSample& a = written.samples[f][m];
      const MarkerSample& b = read.samples[f][m];
      ASSERT_EQ(a.valid, b.valid) << "frame " << f << " marker " << m;
      if (!a.valid) continue;
      for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(b.position_mm[k], static_cast<double>(static_cast<float>(a.position_mm[k])));
      }
      EXPECT_EQ(a.status, b.status);  // Gap-filled keeps its meaning.
      if (a.status != MarkerStatus::kFilled) {
        EXPECT_NEAR(b.residual_mm, a.residual_mm, 0.0051);
        EXPECT_GT(b.residual_mm, 0);
      }
    }
  }
}

// An independent reading of the bytes by the C3D specification's word offsets.
TEST(C3d, TheFileFollowsTheSpecificationsLayout) {
  const MarkerTrajectories written = RandomTrajectories(3, 7, 2);
  const fs::path path = TestPath("layout.c3d");
  WriteC3d(written, path);
  const std::vector<uint8_t> bytes = ReadBytes(path);
  auto word = [&](int one_based) {  // 16-bit little-endian word of the header block.
    return static_cast<int16_t>(bytes[2 * (one_based - 1)] | (bytes[2 * (one_based - 1) + 1] << 8));
  };
  auto float_at = [&](size_t offset) {
    uint32_t bits;
    std::memcpy(&bits, &bytes[offset], 4);
    return std::bit_cast<float>(bits);
  };
  EXPECT_EQ(bytes.size() % 512, 0u);
  EXPECT_EQ(bytes[0], 2);          // Parameter section in block 2.
  EXPECT_EQ(bytes[1], 0x50);       // The key.
  EXPECT_EQ(word(2), 7);           // Points.
  EXPECT_EQ(word(4), 1);           // First frame.
  EXPECT_EQ(word(5), 3);           // Last frame.
  EXPECT_LT(float_at(12), 0);      // Words 7-8: scale < 0, floating-point data.
  EXPECT_EQ(float_at(20), 30.0f);  // Words 11-12: frame rate.
  const int data_start = word(9);
  EXPECT_EQ(bytes[512 + 1], 0x50);
  EXPECT_EQ(bytes[512 + 3], 84);              // Intel.
  EXPECT_EQ(bytes[512 + 2], data_start - 2);  // The parameter blocks fill the gap exactly.
  // The first group is POINT with id -1.
  EXPECT_EQ(bytes[512 + 4], 5);
  EXPECT_EQ(static_cast<int8_t>(bytes[512 + 5]), -1);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(&bytes[512 + 6]), 5), "POINT");
  // The first point of the first frame: X Y Z and the residual word.
  const size_t data = static_cast<size_t>(data_start - 1) * 512;
  const MarkerSample& first = written.samples[0][0];
  if (first.valid) {
    EXPECT_EQ(float_at(data), static_cast<float>(first.position_mm.x()));
    EXPECT_EQ(float_at(data + 8), static_cast<float>(first.position_mm.z()));
    EXPECT_GE(float_at(data + 12), 0);
  } else {
    EXPECT_EQ(float_at(data + 12), -1.0f);
  }
  // The labels are in the file, padded with spaces.
  const std::string text(bytes.begin(), bytes.end());
  EXPECT_NE(text.find("brow_left_inner"), std::string::npos);
  EXPECT_NE(text.find("LABELS"), std::string::npos);
}

// Writes C3D files in other processors' byte orders and data formats, as other capture systems
// do, so that the reader is tested on files facecap's writer never makes.
enum class Processor { kIntel = 84, kDec = 85, kMips = 86 };

class ForeignC3dBuilder {
 public:
  explicit ForeignC3dBuilder(Processor processor)
      : processor_(processor), big_endian_(processor == Processor::kMips) {}

  std::vector<uint8_t> Build(const std::vector<std::string>& labels, float scale, float rate,
                             const std::string& units,
                             const std::vector<std::vector<std::array<float, 4>>>& frames) {
    std::vector<uint8_t> header(512, 0), parameters(512, 0);
    const int data_start = 3;
    header[0] = 2;
    header[1] = 0x50;
    Put16(header, 2, static_cast<int16_t>(labels.size()));
    Put16(header, 6, 1);
    Put16(header, 8, static_cast<int16_t>(frames.size()));
    PutF(header, 12, scale);
    Put16(header, 16, data_start);
    PutF(header, 20, rate);
    parameters[1] = 0x50;
    parameters[2] = 1;
    parameters[3] = static_cast<uint8_t>(processor_);
    size_t at = 4;
    auto record = [&](const std::string& name, int8_t id, std::vector<uint8_t> body, bool last) {
      parameters[at] = static_cast<uint8_t>(name.size());
      parameters[at + 1] = static_cast<uint8_t>(id);
      std::memcpy(&parameters[at + 2], name.data(), name.size());
      const size_t offset_at = at + 2 + name.size();
      body.push_back(0);  // Description length.
      std::memcpy(&parameters[offset_at + 2], body.data(), body.size());
      Put16(parameters, offset_at, last ? 0 : static_cast<int16_t>(2 + body.size()));
      at = offset_at + 2 + body.size();
    };
    record("POINT", -1, {}, false);
    std::vector<uint8_t> used = {2, 0, 0, 0};  // int16, no dimensions, the value.
    Put16(used, 2, static_cast<int16_t>(labels.size()));
    record("USED", 1, used, false);
    std::vector<uint8_t> scale_body = {4, 0, 0, 0, 0, 0};
    PutF(scale_body, 2, scale);
    record("SCALE", 1, scale_body, false);
    std::vector<uint8_t> units_body = {static_cast<uint8_t>(-1), 1,
                                       static_cast<uint8_t>(units.size())};
    units_body.insert(units_body.end(), units.begin(), units.end());
    record("UNITS", 1, units_body, false);
    std::vector<uint8_t> labels_body = {static_cast<uint8_t>(-1), 2, 8,
                                        static_cast<uint8_t>(labels.size())};
    for (const std::string& label : labels) {
      std::string padded = label + std::string(8 - label.size(), ' ');
      labels_body.insert(labels_body.end(), padded.begin(), padded.end());
    }
    record("LABELS", 1, labels_body, true);

    std::vector<uint8_t> data;
    for (const auto& frame : frames) {
      for (const auto& point : frame) {
        for (int k = 0; k < 4; ++k) {
          const float value = point[k];
          if (scale < 0) {
            std::vector<uint8_t> bytes(4);
            PutF(bytes, 0, value);
            data.insert(data.end(), bytes.begin(), bytes.end());
          } else {
            std::vector<uint8_t> bytes(2);
            // Integer data: coordinates in units of scale, the residual word as it is.
            Put16(bytes, 0, static_cast<int16_t>(std::lround(k == 3 ? value : value / scale)));
            data.insert(data.end(), bytes.begin(), bytes.end());
          }
        }
      }
    }
    data.resize((data.size() + 511) / 512 * 512);
    std::vector<uint8_t> file = header;
    file.insert(file.end(), parameters.begin(), parameters.end());
    file.insert(file.end(), data.begin(), data.end());
    return file;
  }

 private:
  void Put16(std::vector<uint8_t>& bytes, size_t at, int16_t value) const {
    const auto bits = static_cast<uint16_t>(value);
    bytes[at + (big_endian_ ? 1 : 0)] = bits & 0xff;
    bytes[at + (big_endian_ ? 0 : 1)] = bits >> 8;
  }
  void PutF(std::vector<uint8_t>& bytes, size_t at, float value) const {
    if (processor_ == Processor::kDec) {
      // VAX F_floating: IEEE bits of 4 x value with the two 16-bit halves swapped.
      const auto bits = std::bit_cast<uint32_t>(4.0f * value);
      bytes[at] = (bits >> 16) & 0xff;
      bytes[at + 1] = bits >> 24;
      bytes[at + 2] = bits & 0xff;
      bytes[at + 3] = (bits >> 8) & 0xff;
      return;
    }
    const auto bits = std::bit_cast<uint32_t>(value);
    for (int i = 0; i < 4; ++i) {
      bytes[at + (big_endian_ ? 3 - i : i)] = (bits >> (8 * i)) & 0xff;
    }
  }
  Processor processor_;
  bool big_endian_;
};

void WriteBytes(const fs::path& path, const std::vector<uint8_t>& bytes) {
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

TEST(C3d, ReadsBigEndianFloatFilesInMetres) {
  ForeignC3dBuilder builder(Processor::kMips);
  const fs::path path = TestPath("mips.c3d");
  WriteBytes(path, builder.Build({"NOSE", "CHIN"}, -0.001f, 120.0f, "m",
                                 {{{0.1f, 0.2f, 0.8f, 3.0f}, {0, 0, 0, -1.0f}},
                                  {{0.1f, 0.25f, 0.8f, 2.0f}, {0.05f, -0.1f, 0.75f, 1.0f}}}));
  const MarkerTrajectories read = ReadC3d(path);
  ASSERT_EQ(read.labels, (std::vector<std::string>{"NOSE", "CHIN"}));
  EXPECT_EQ(read.frame_count(), 2);
  EXPECT_NEAR(read.samples[0][0].position_mm.y(), 200.0, 1e-3);
  EXPECT_FALSE(read.samples[0][1].valid);
  EXPECT_TRUE(read.samples[1][1].valid);
  EXPECT_NEAR(read.samples[1][1].position_mm.z(), 750.0, 1e-3);
  EXPECT_NEAR(read.samples[0][0].residual_mm, 3 * 0.001 * 1000, 1e-6);
}

TEST(C3d, ReadsScaledIntegerFiles) {
  ForeignC3dBuilder builder(Processor::kIntel);
  const fs::path path = TestPath("integer.c3d");
  WriteBytes(path, builder.Build({"A"}, 0.1f, 60.0f, "mm", {{{12.3f, -45.6f, 789.0f, 5.0f}}}));
  const MarkerTrajectories read = ReadC3d(path);
  ASSERT_EQ(read.frame_count(), 1);
  EXPECT_NEAR(read.samples[0][0].position_mm.x(), 12.3, 1e-4);
  EXPECT_NEAR(read.samples[0][0].position_mm.y(), -45.6, 1e-4);
  EXPECT_NEAR(read.samples[0][0].position_mm.z(), 789.0, 1e-3);
  EXPECT_NEAR(read.rate_hz, 60.0, 0);
}

TEST(C3d, ReadsDecFloatFiles) {
  ForeignC3dBuilder builder(Processor::kDec);
  const std::filesystem::path path = TestPath("dec.c3d");
  WriteBytes(path, builder.Build({"L1", "L2"}, -1.0f, 50.0f, "mm",
                                 {{{1.0f, -2.5f, 812.25f, 4.0f}, {0.0f, 0.0f, 0.0f, -1.0f}}}));
  const MarkerTrajectories read = ReadC3d(path);
  EXPECT_EQ(read.rate_hz, 50.0);
  EXPECT_EQ(read.samples[0][0].position_mm, Eigen::Vector3d(1.0, -2.5, 812.25));
  EXPECT_EQ(read.samples[0][0].residual_mm, 4.0);
  EXPECT_FALSE(read.samples[0][1].valid);
}

TEST(C3d, RejectsAFileThatIsNotC3dAndATruncatedOne) {
  const fs::path not_c3d = TestPath("not.c3d");
  std::ofstream(not_c3d) << std::string(2048, 'x');
  EXPECT_THROW(ReadC3d(not_c3d), Error);

  const fs::path path = TestPath("truncated.c3d");
  WriteC3d(RandomTrajectories(200, 50, 3), path);
  std::vector<uint8_t> bytes = ReadBytes(path);
  bytes.resize(bytes.size() / 2);
  WriteBytes(path, bytes);
  try {
    ReadC3d(path);
    FAIL() << "expected a truncated file to be rejected";
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::kBadInput);
    EXPECT_NE(std::string(error.what()).find("frame"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("truncated.c3d"), std::string::npos);
  }
}

TEST(C3d, RefusesWhatC3dCannotHold) {
  MarkerTrajectories too_many = RandomTrajectories(1, 256, 4);
  EXPECT_THROW(WriteC3d(too_many, TestPath("too_many.c3d")), Error);
  EXPECT_FALSE(fs::exists(TestPath("too_many.c3d")));
}

}  // namespace
}  // namespace facecap
