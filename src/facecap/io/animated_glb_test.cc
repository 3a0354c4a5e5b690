#include "facecap/io/animated_glb.h"

#include <gtest/gtest.h>
#include <tiny_gltf.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>

#include "facecap/io/test_meshes.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {
namespace fs = std::filesystem;

using testing::SmallAnimatedCube;

std::vector<float> ReadFloats(const tinygltf::Model& model, int accessor_index) {
  const tinygltf::Accessor& accessor = model.accessors.at(accessor_index);
  const tinygltf::BufferView& view = model.bufferViews.at(accessor.bufferView);
  const int components = tinygltf::GetNumComponentsInType(accessor.type);
  std::vector<float> values(accessor.count * components);
  std::memcpy(values.data(),
              model.buffers.at(view.buffer).data.data() + view.byteOffset + accessor.byteOffset,
              values.size() * sizeof(float));
  return values;
}

fs::path TestPath(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("facecap_glb_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

TEST(AnimatedGlb, ReadsBackWithTinyGltf) {
  const AnimatedMesh mesh = SmallAnimatedCube();
  const fs::path path = TestPath("cube.glb");
  WriteAnimatedGlb(mesh, path);

  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string error, warning;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &error, &warning, path.string())) << error;
  ASSERT_EQ(model.meshes.size(), 1u);
  const tinygltf::Primitive& primitive = model.meshes[0].primitives.at(0);
  ASSERT_EQ(primitive.targets.size(), 2u);
  // Positions in metres.
  const std::vector<float> positions = ReadFloats(model, primitive.attributes.at("POSITION"));
  EXPECT_FLOAT_EQ(positions[0], -0.010f);
  const std::vector<float> lift = ReadFloats(model, primitive.targets[0].at("POSITION"));
  EXPECT_FLOAT_EQ(lift[3 * 2 + 1], 0.005f);
  ASSERT_EQ(model.animations.size(), 1u);
  const tinygltf::Animation& animation = model.animations[0];
  ASSERT_EQ(animation.channels.size(), 3u);
  for (const tinygltf::AnimationChannel& channel : animation.channels) {
    const tinygltf::AnimationSampler& sampler = animation.samplers.at(channel.sampler);
    const std::vector<float> times = ReadFloats(model, sampler.input);
    ASSERT_EQ(times.size(), 12u);
    EXPECT_FLOAT_EQ(times[3], 0.1f);
    const std::vector<float> values = ReadFloats(model, sampler.output);
    if (channel.target_path == "weights") {
      ASSERT_EQ(values.size(), 24u);
      EXPECT_FLOAT_EQ(values[2 * 5 + 0], 5 / 11.0f);
      EXPECT_FLOAT_EQ(values[2 * 5 + 1], static_cast<float>(-0.25 + 1.1 * 5 / 11.0));
    } else if (channel.target_path == "translation") {
      EXPECT_FLOAT_EQ(values[3 * 4 + 0], 0.004f);
      EXPECT_FLOAT_EQ(values[3 * 4 + 2], 0.8f);
    } else {
      ASSERT_EQ(channel.target_path, "rotation");
      // Frame 11 turns 0.6 rad about y: quaternion (0, sin 0.3, 0, cos 0.3).
      EXPECT_NEAR(values[4 * 11 + 1], std::sin(0.3), 1e-6);
      EXPECT_NEAR(values[4 * 11 + 3], std::cos(0.3), 1e-6);
    }
  }
}

// The Khronos validator (npm gltf-validator, installed into web/ by scripts/install-deps.sh)
// finds no error.
TEST(AnimatedGlb, KhronosValidatorReportsNoErrors) {
  const char* source_dir = std::getenv("FACECAP_SOURCE_DIR");
  ASSERT_NE(source_dir, nullptr);
  const fs::path script = fs::path(source_dir) / "web" / "tools" / "validate-gltf.mjs";
  ASSERT_TRUE(fs::exists(fs::path(source_dir) / "web" / "node_modules" / "gltf-validator"))
      << "run scripts/install-deps.sh to install the web tools";
  const fs::path path = TestPath("validate.glb");
  WriteAnimatedGlb(SmallAnimatedCube(), path);
  const std::string command = "node " + script.string() + " " + path.string() + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  std::string output;
  char buffer[512];
  while (size_t n = std::fread(buffer, 1, sizeof(buffer), pipe)) output.append(buffer, n);
  const int status = ::pclose(pipe);
  EXPECT_EQ(status, 0) << output;
  EXPECT_NE(output.find("\"errors\":0"), std::string::npos) << output;
}

TEST(AnimatedGlb, RejectsInconsistentInputAndWritesNothing) {
  AnimatedMesh mesh = SmallAnimatedCube();
  mesh.weights[3].pop_back();
  const fs::path path = TestPath("bad.glb");
  EXPECT_THROW(WriteAnimatedGlb(mesh, path), Error);
  EXPECT_FALSE(fs::exists(path));
  mesh = SmallAnimatedCube();
  mesh.triangles[0][1] = 8;
  EXPECT_THROW(WriteAnimatedGlb(mesh, path), Error);
}

}  // namespace
}  // namespace facecap
