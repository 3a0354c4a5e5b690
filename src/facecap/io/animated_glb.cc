#include "facecap/io/animated_glb.h"

#include <tiny_gltf.h>

#include <cstring>

#include "facecap/util/atomic_file.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

constexpr double kMetresPerMm = 1e-3;

// Appends typed data to the single buffer and makes a buffer view and an accessor for it.
class GltfBuilder {
 public:
  explicit GltfBuilder(tinygltf::Model& model) : model_(model) { model_.buffers.emplace_back(); }

  int AddFloats(const std::vector<float>& values, int type, int components, int target,
                bool with_bounds) {
    const int view = AddView(values.data(), values.size() * sizeof(float), target);
    tinygltf::Accessor accessor;
    accessor.bufferView = view;
    accessor.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    accessor.count = values.size() / components;
    accessor.type = type;
    if (with_bounds) {
      accessor.minValues.assign(components, std::numeric_limits<double>::max());
      accessor.maxValues.assign(components, std::numeric_limits<double>::lowest());
      for (size_t i = 0; i < values.size(); ++i) {
        const int c = static_cast<int>(i % components);
        accessor.minValues[c] = std::min<double>(accessor.minValues[c], values[i]);
        accessor.maxValues[c] = std::max<double>(accessor.maxValues[c], values[i]);
      }
    }
    model_.accessors.push_back(accessor);
    return static_cast<int>(model_.accessors.size()) - 1;
  }

  int AddIndices(const std::vector<uint32_t>& indices) {
    const int view = AddView(indices.data(), indices.size() * sizeof(uint32_t),
                             TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    tinygltf::Accessor accessor;
    accessor.bufferView = view;
    accessor.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    accessor.count = indices.size();
    accessor.type = TINYGLTF_TYPE_SCALAR;
    model_.accessors.push_back(accessor);
    return static_cast<int>(model_.accessors.size()) - 1;
  }

 private:
  int AddView(const void* data, size_t bytes, int target) {
    std::vector<unsigned char>& buffer = model_.buffers.front().data;
    buffer.resize((buffer.size() + 3) / 4 * 4);  // Accessors must be 4-byte aligned.
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buffer.size();
    view.byteLength = bytes;
    if (target != 0) view.target = target;
    buffer.resize(buffer.size() + bytes);
    std::memcpy(buffer.data() + view.byteOffset, data, bytes);
    model_.bufferViews.push_back(view);
    return static_cast<int>(model_.bufferViews.size()) - 1;
  }

  tinygltf::Model& model_;
};

std::vector<float> Flatten(const std::vector<Eigen::Vector3d>& vectors, double scale) {
  std::vector<float> values;
  values.reserve(3 * vectors.size());
  for (const Eigen::Vector3d& v : vectors) {
    for (int k = 0; k < 3; ++k) values.push_back(static_cast<float>(scale * v[k]));
  }
  return values;
}

std::vector<double> QuaternionXyzw(const Eigen::Quaterniond& q) {
  return {q.x(), q.y(), q.z(), q.w()};
}

}  // namespace

void AnimatedMesh::Check(const std::string& source) const {
  const size_t vertex_count = positions_mm.size();
  if (vertex_count == 0 || triangles.empty()) throw BadInput(source, "the mesh is empty");
  if (normals.size() != vertex_count) {
    throw BadInput(source, "the mesh has " + std::to_string(normals.size()) + " normals for " +
                               std::to_string(vertex_count) + " vertices");
  }
  for (const Eigen::Vector3i& triangle : triangles) {
    if (triangle.minCoeff() < 0 || triangle.maxCoeff() >= static_cast<int>(vertex_count)) {
      throw BadInput(source, "a triangle refers to a vertex that does not exist");
    }
  }
  for (const MorphTarget& target : targets) {
    if (target.position_deltas_mm.size() != vertex_count) {
      throw BadInput(source + ": morph target '" + target.name + "'",
                     "has " + std::to_string(target.position_deltas_mm.size()) +
                         " displacements for " + std::to_string(vertex_count) + " vertices");
    }
  }
  if (!(frame_rate_hz > 0)) throw BadInput(source, "the frame rate must be > 0");
  for (size_t frame = 0; frame < weights.size(); ++frame) {
    if (weights[frame].size() != targets.size()) {
      throw BadInput(source + ": frame " + std::to_string(frame),
                     "has " + std::to_string(weights[frame].size()) + " weights for " +
                         std::to_string(targets.size()) + " morph targets");
    }
    for (double w : weights[frame]) {
      if (!std::isfinite(w)) {
        throw BadInput(source + ": frame " + std::to_string(frame), "a weight is not finite");
      }
    }
  }
  if (!rig_from_face.empty() && rig_from_face.size() != weights.size()) {
    throw BadInput(source, "the head pose has " + std::to_string(rig_from_face.size()) +
                               " frames and the weights " + std::to_string(weights.size()));
  }
}

void WriteAnimatedGlb(const AnimatedMesh& mesh, const std::filesystem::path& path) {
  mesh.Check(path.string());
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "facecap";
  GltfBuilder builder(model);

  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  primitive.attributes["POSITION"] =
      builder.AddFloats(Flatten(mesh.positions_mm, kMetresPerMm), TINYGLTF_TYPE_VEC3, 3,
                        TINYGLTF_TARGET_ARRAY_BUFFER, true);
  primitive.attributes["NORMAL"] = builder.AddFloats(Flatten(mesh.normals, 1.0), TINYGLTF_TYPE_VEC3,
                                                     3, TINYGLTF_TARGET_ARRAY_BUFFER, false);
  std::vector<uint32_t> indices;
  for (const Eigen::Vector3i& triangle : mesh.triangles) {
    for (int k = 0; k < 3; ++k) indices.push_back(static_cast<uint32_t>(triangle[k]));
  }
  primitive.indices = builder.AddIndices(indices);
  tinygltf::Value::Array target_names;
  for (const MorphTarget& target : mesh.targets) {
    primitive.targets.push_back(
        {{"POSITION",
          builder.AddFloats(Flatten(target.position_deltas_mm, kMetresPerMm), TINYGLTF_TYPE_VEC3, 3,
                            TINYGLTF_TARGET_ARRAY_BUFFER, true)}});
    target_names.emplace_back(target.name);
  }
  tinygltf::Material skin;
  skin.name = "skin";
  skin.pbrMetallicRoughness.baseColorFactor = {0.85, 0.68, 0.58, 1.0};
  skin.pbrMetallicRoughness.metallicFactor = 0.0;
  skin.pbrMetallicRoughness.roughnessFactor = 0.6;
  model.materials.push_back(skin);
  primitive.material = 0;

  tinygltf::Mesh face_mesh;
  face_mesh.name = "face";
  face_mesh.primitives.push_back(primitive);
  face_mesh.weights.assign(mesh.targets.size(), 0.0);
  // three.js and Blender name morph targets from extras.targetNames.
  tinygltf::Value::Object extras;
  extras["targetNames"] = tinygltf::Value(target_names);
  face_mesh.extras = tinygltf::Value(extras);
  model.meshes.push_back(face_mesh);

  tinygltf::Node rig_node;
  rig_node.name = "rig";
  // The rig frame has y down and z forward; glTF has y up and z toward the viewer: a half turn
  // about x maps one onto the other.
  rig_node.rotation = {1.0, 0.0, 0.0, 0.0};
  rig_node.children = {1};
  tinygltf::Node face_node;
  face_node.name = "face";
  face_node.mesh = 0;
  if (!mesh.rig_from_face.empty()) {
    const Rigid3& first = mesh.rig_from_face.front();
    face_node.rotation = QuaternionXyzw(first.RotationQuaternion().normalized());
    face_node.translation = {first.translation.x() * kMetresPerMm,
                             first.translation.y() * kMetresPerMm,
                             first.translation.z() * kMetresPerMm};
  }
  model.nodes = {rig_node, face_node};
  model.scenes.push_back({});
  model.scenes[0].nodes = {0};
  model.defaultScene = 0;

  const size_t frames = mesh.weights.size();
  if (frames > 0) {
    std::vector<float> times(frames);
    for (size_t f = 0; f < frames; ++f) times[f] = static_cast<float>(f / mesh.frame_rate_hz);
    const int time_accessor = builder.AddFloats(times, TINYGLTF_TYPE_SCALAR, 1, 0, true);
    tinygltf::Animation animation;
    animation.name = "take";
    auto add_channel = [&](const std::vector<float>& values, int type, int components,
                           const std::string& path_name) {
      tinygltf::AnimationSampler sampler;
      sampler.input = time_accessor;
      sampler.output = builder.AddFloats(values, type, components, 0, false);
      sampler.interpolation = "LINEAR";
      animation.samplers.push_back(sampler);
      tinygltf::AnimationChannel channel;
      channel.sampler = static_cast<int>(animation.samplers.size()) - 1;
      channel.target_node = 1;
      channel.target_path = path_name;
      animation.channels.push_back(channel);
    };
    if (!mesh.targets.empty()) {
      std::vector<float> weights;
      for (const std::vector<double>& row : mesh.weights) {
        for (double w : row) weights.push_back(static_cast<float>(w));
      }
      add_channel(weights, TINYGLTF_TYPE_SCALAR, 1, "weights");
    }
    if (!mesh.rig_from_face.empty()) {
      std::vector<float> translations, rotations;
      Eigen::Quaterniond previous = mesh.rig_from_face.front().RotationQuaternion();
      for (const Rigid3& pose : mesh.rig_from_face) {
        for (int k = 0; k < 3; ++k) translations.push_back(pose.translation[k] * kMetresPerMm);
        // Keep consecutive quaternions in one hemisphere so that interpolation takes the short way.
        Eigen::Quaterniond q = pose.RotationQuaternion().normalized();
        if (q.dot(previous) < 0) q.coeffs() = -q.coeffs();
        previous = q;
        for (double c : QuaternionXyzw(q)) rotations.push_back(static_cast<float>(c));
      }
      add_channel(translations, TINYGLTF_TYPE_VEC3, 3, "translation");
      add_channel(rotations, TINYGLTF_TYPE_VEC4, 4, "rotation");
    }
    model.animations.push_back(animation);
  }

  AtomicFile file(path);
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToFile(&model, file.temporary_path().string(), false, true, true,
                                   true)) {
    throw Failure(path.string(), "cannot write the glTF file", "check the free disk space");
  }
  file.Commit();
}

}  // namespace facecap
