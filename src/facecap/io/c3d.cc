#include "facecap/io/c3d.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>

#include "facecap/util/atomic_file.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

constexpr int kBlockBytes = 512;
constexpr uint8_t kKey = 0x50;
constexpr uint8_t kProcessorIntel = 84;
constexpr uint8_t kProcessorDec = 85;
constexpr uint8_t kProcessorMips = 86;
// POINT:SCALE: negative means floating-point data; its magnitude is the residual's unit in mm.
constexpr float kPointScale = -0.01f;

// ---------------------------------------------------------------- writing (Intel order)

class ByteWriter {
 public:
  void U8(uint8_t value) { bytes_.push_back(value); }
  void I8(int8_t value) { bytes_.push_back(static_cast<uint8_t>(value)); }
  void I16(int16_t value) {
    const auto bits = static_cast<uint16_t>(value);
    bytes_.push_back(bits & 0xff);
    bytes_.push_back(bits >> 8);
  }
  void F32(float value) {
    const auto bits = std::bit_cast<uint32_t>(value);
    for (int shift = 0; shift < 32; shift += 8) bytes_.push_back((bits >> shift) & 0xff);
  }
  void Text(const std::string& text) { bytes_.insert(bytes_.end(), text.begin(), text.end()); }
  void PadToBlock() {
    bytes_.resize((bytes_.size() + kBlockBytes - 1) / kBlockBytes * kBlockBytes);
  }
  void PutI16At(size_t offset, int16_t value) {
    const auto bits = static_cast<uint16_t>(value);
    bytes_[offset] = bits & 0xff;
    bytes_[offset + 1] = bits >> 8;
  }
  size_t size() const { return bytes_.size(); }
  std::vector<uint8_t>& bytes() { return bytes_; }

 private:
  std::vector<uint8_t> bytes_;
};

// One parameter's value: a type (-1 char, 2 int16, 4 float), dimensions and the data bytes.
struct ParameterValue {
  int8_t type;
  std::vector<uint8_t> dimensions;
  ByteWriter data;
};

ParameterValue Int16Value(std::vector<int16_t> values, bool scalar) {
  ParameterValue value{2, {}, {}};
  if (!scalar) value.dimensions = {static_cast<uint8_t>(values.size())};
  for (int16_t v : values) value.data.I16(v);
  return value;
}

ParameterValue FloatValue(float v) {
  ParameterValue value{4, {}, {}};
  value.data.F32(v);
  return value;
}

ParameterValue TextValue(const std::string& text) {
  ParameterValue value{-1, {static_cast<uint8_t>(text.size())}, {}};
  value.data.Text(text);
  return value;
}

// A 2-D character array: `strings` padded with spaces to a common width.
ParameterValue TextArray(const std::vector<std::string>& strings, size_t width) {
  ParameterValue value{-1, {static_cast<uint8_t>(width), static_cast<uint8_t>(strings.size())}, {}};
  for (const std::string& text : strings)
    value.data.Text(text + std::string(width - text.size(), ' '));
  return value;
}

class ParameterSectionWriter {
 public:
  void Group(int8_t id, const std::string& name, const std::string& description) {
    BeginRecord();
    out_.I8(static_cast<int8_t>(name.size()));
    out_.I8(static_cast<int8_t>(-id));  // Groups carry negative ids.
    out_.Text(name);
    next_offset_at_ = out_.size();
    out_.I16(0);
    out_.U8(static_cast<uint8_t>(description.size()));
    out_.Text(description);
  }

  void Parameter(int8_t group_id, const std::string& name, ParameterValue value,
                 const std::string& description = "") {
    BeginRecord();
    out_.I8(static_cast<int8_t>(name.size()));
    out_.I8(group_id);
    out_.Text(name);
    next_offset_at_ = out_.size();
    out_.I16(0);
    out_.I8(value.type);
    out_.U8(static_cast<uint8_t>(value.dimensions.size()));
    for (uint8_t dimension : value.dimensions) out_.U8(dimension);
    out_.bytes().insert(out_.bytes().end(), value.data.bytes().begin(), value.data.bytes().end());
    out_.U8(static_cast<uint8_t>(description.size()));
    out_.Text(description);
  }

  // The last record keeps offset 0, which ends the section for readers.
  std::vector<uint8_t> Finish() {
    out_.PadToBlock();
    out_.bytes()[2] = static_cast<uint8_t>(out_.size() / kBlockBytes);
    return out_.bytes();
  }

  ParameterSectionWriter() {
    out_.U8(1);
    out_.U8(kKey);
    out_.U8(0);  // Number of blocks, set by Finish.
    out_.U8(kProcessorIntel);
  }

 private:
  // The offset word of the previous record points from itself to the start of this one.
  void BeginRecord() {
    if (next_offset_at_) {
      out_.PutI16At(*next_offset_at_, static_cast<int16_t>(out_.size() - *next_offset_at_));
    }
  }

  ByteWriter out_;
  std::optional<size_t> next_offset_at_;
};

// The residual word of a sample (the fourth float of each point).
float ResidualWord(const MarkerSample& sample) {
  if (!sample.valid) return -1.0f;
  if (sample.status == MarkerStatus::kFilled) return 0.0f;  // C3D: residual 0 is gap-filled.
  const double steps = std::round(sample.residual_mm / std::abs(kPointScale));
  return static_cast<float>(std::clamp(steps, 1.0, 255.0));
}

// ---------------------------------------------------------------- reading

class ByteReader {
 public:
  ByteReader(const std::vector<uint8_t>& bytes, std::string source)
      : bytes_(bytes), source_(std::move(source)) {}

  void SetProcessor(uint8_t processor) { processor_ = processor; }

  const uint8_t* At(size_t offset, size_t count) const {
    if (offset + count > bytes_.size()) {
      throw BadInput(source_,
                     "is truncated: needs " + std::to_string(offset + count) + " bytes, has " +
                         std::to_string(bytes_.size()),
                     "the file was cut short; export it again");
    }
    return bytes_.data() + offset;
  }
  uint8_t U8(size_t offset) const { return *At(offset, 1); }
  int8_t I8(size_t offset) const { return static_cast<int8_t>(U8(offset)); }
  int16_t I16(size_t offset) const {
    const uint8_t* b = At(offset, 2);
    const uint16_t bits = processor_ == kProcessorMips ? (b[0] << 8) | b[1] : b[0] | (b[1] << 8);
    return static_cast<int16_t>(bits);
  }
  uint16_t U16(size_t offset) const { return static_cast<uint16_t>(I16(offset)); }
  float F32(size_t offset) const {
    const uint8_t* b = At(offset, 4);
    uint32_t bits;
    if (processor_ == kProcessorMips) {
      bits = (uint32_t(b[0]) << 24) | (uint32_t(b[1]) << 16) | (uint32_t(b[2]) << 8) | b[3];
    } else if (processor_ == kProcessorDec) {
      // VAX F_floating: the 16-bit halves swapped against IEEE, and an exponent bias 2 higher.
      bits = (uint32_t(b[1]) << 24) | (uint32_t(b[0]) << 16) | (uint32_t(b[3]) << 8) | b[2];
      return bits == 0 ? 0.0f : std::bit_cast<float>(bits) / 4.0f;
    } else {
      bits = b[0] | (uint32_t(b[1]) << 8) | (uint32_t(b[2]) << 16) | (uint32_t(b[3]) << 24);
    }
    return std::bit_cast<float>(bits);
  }
  const std::string& source() const { return source_; }

 private:
  const std::vector<uint8_t>& bytes_;
  std::string source_;
  uint8_t processor_ = kProcessorIntel;
};

struct RawParameter {
  int8_t type = 0;
  std::vector<int> dimensions;
  size_t data_offset = 0;
};

using ParameterTable = std::map<std::string, RawParameter>;  // "GROUP:NAME", upper case.

std::string Upper(std::string text) {
  for (char& c : text) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return text;
}

std::string Trimmed(std::string text) {
  while (!text.empty() && (text.back() == ' ' || text.back() == '\0')) text.pop_back();
  size_t start = 0;
  while (start < text.size() && text[start] == ' ') ++start;
  return text.substr(start);
}

ParameterTable ReadParameters(const ByteReader& reader, size_t section_start) {
  std::map<int, std::string> group_names;
  struct Pending {
    int group_id;
    std::string name;
    RawParameter parameter;
  };
  std::vector<Pending> pending;
  const int block_count = reader.U8(section_start + 2);
  const size_t section_end =
      section_start + static_cast<size_t>(std::max(block_count, 1)) * kBlockBytes;
  size_t at = section_start + 4;
  while (at + 2 <= section_end) {
    const int name_length = std::abs(reader.I8(at));
    const int id = reader.I8(at + 1);
    if (name_length == 0 || id == 0) break;
    const std::string name = Upper(
        std::string(reinterpret_cast<const char*>(reader.At(at + 2, name_length)), name_length));
    const size_t offset_at = at + 2 + name_length;
    const int next = reader.I16(offset_at);
    if (id < 0) {
      group_names[-id] = name;
    } else {
      RawParameter parameter;
      parameter.type = reader.I8(offset_at + 2);
      const int dimension_count = reader.U8(offset_at + 3);
      for (int d = 0; d < dimension_count; ++d)
        parameter.dimensions.push_back(reader.U8(offset_at + 4 + d));
      parameter.data_offset = offset_at + 4 + dimension_count;
      pending.push_back({id, name, parameter});
    }
    if (next <= 0) break;
    at = offset_at + next;
  }
  ParameterTable table;
  for (const Pending& p : pending) {
    const auto group = group_names.find(p.group_id);
    if (group != group_names.end()) table[group->second + ":" + p.name] = p.parameter;
  }
  return table;
}

const RawParameter* Find(const ParameterTable& table, const std::string& key) {
  const auto found = table.find(key);
  return found == table.end() ? nullptr : &found->second;
}

std::optional<double> Number(const ByteReader& reader, const ParameterTable& table,
                             const std::string& key) {
  const RawParameter* parameter = Find(table, key);
  if (parameter == nullptr) return std::nullopt;
  switch (parameter->type) {
    case 1:
      return reader.U8(parameter->data_offset);
    case 2:
      return reader.I16(parameter->data_offset);
    case 4:
      return reader.F32(parameter->data_offset);
    default:
      return std::nullopt;
  }
}

std::vector<std::string> Strings(const ByteReader& reader, const RawParameter& parameter) {
  if (parameter.type != -1 || parameter.dimensions.empty()) return {};
  const int width = parameter.dimensions[0];
  const int count = parameter.dimensions.size() > 1 ? parameter.dimensions[1] : 1;
  std::vector<std::string> strings;
  for (int i = 0; i < count; ++i) {
    const char* text =
        reinterpret_cast<const char*>(reader.At(parameter.data_offset + i * width, width));
    strings.push_back(Trimmed(std::string(text, width)));
  }
  return strings;
}

}  // namespace

void WriteC3d(const MarkerTrajectories& trajectories, const std::filesystem::path& path) {
  const std::string source = path.string();
  trajectories.Check(source);
  if (trajectories.marker_count() > 255) {
    throw BadInput(source, "C3D's POINT:LABELS holds at most 255 markers, the take has " +
                               std::to_string(trajectories.marker_count()));
  }
  size_t label_width = 4;
  for (const std::string& label : trajectories.labels)
    label_width = std::max(label_width, label.size());
  if (label_width > 255) throw BadInput(source, "a marker label is longer than 255 characters");

  const int frames = trajectories.frame_count();
  const int points = trajectories.marker_count();
  // The data start block is a parameter, so the section is laid out once to learn its size.
  auto parameter_section = [&](int16_t data_start) {
    ParameterSectionWriter section;
    section.Group(1, "POINT", "3-D marker trajectories");
    section.Parameter(1, "USED", Int16Value({static_cast<int16_t>(points)}, true));
    section.Parameter(1, "SCALE", FloatValue(kPointScale), "negative: floating-point data");
    section.Parameter(1, "RATE", FloatValue(static_cast<float>(trajectories.rate_hz)), "Hz");
    section.Parameter(1, "DATA_START", Int16Value({data_start}, true));
    section.Parameter(1, "FRAMES",
                      Int16Value({static_cast<int16_t>(std::min(frames, 65535))}, true));
    section.Parameter(1, "UNITS", TextValue("mm"));
    section.Parameter(1, "LABELS", TextArray(trajectories.labels, label_width));
    section.Parameter(1, "DESCRIPTIONS",
                      TextArray(std::vector<std::string>(points, "facecap marker"), 14));
    section.Group(2, "ANALOG", "no analog channels");
    section.Parameter(2, "USED", Int16Value({0}, true));
    section.Parameter(2, "RATE", FloatValue(static_cast<float>(trajectories.rate_hz)));
    section.Group(3, "TRIAL", "frame range beyond 65535");
    section.Parameter(3, "ACTUAL_START_FIELD", Int16Value({1, 0}, false));
    section.Parameter(
        3, "ACTUAL_END_FIELD",
        Int16Value({static_cast<int16_t>(frames & 0xffff), static_cast<int16_t>(frames >> 16)},
                   false));
    section.Group(4, "MANUFACTURER", "");
    section.Parameter(4, "COMPANY", TextValue("facecap"));
    section.Parameter(4, "SOFTWARE", TextValue("facecap"));
    return section.Finish();
  };
  const int16_t data_start = static_cast<int16_t>(2 + parameter_section(0).size() / kBlockBytes);
  const std::vector<uint8_t> parameters = parameter_section(data_start);

  ByteWriter header;
  header.U8(2);  // Parameters start in block 2.
  header.U8(kKey);
  header.I16(static_cast<int16_t>(points));
  header.I16(0);  // Analog measurements per frame.
  header.I16(1);  // First frame.
  header.I16(static_cast<int16_t>(std::min(frames, 65535)));
  header.I16(10);  // Largest gap a reader may interpolate.
  header.F32(kPointScale);
  header.I16(data_start);
  header.I16(0);  // Analog samples per frame.
  header.F32(static_cast<float>(trajectories.rate_hz));
  header.PadToBlock();
  header.PutI16At(2 * 149, 12345);  // Word 150: four-character event labels supported.

  WriteFileAtomically(path, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(header.bytes().data()), header.size());
    out.write(reinterpret_cast<const char*>(parameters.data()), parameters.size());
    ByteWriter data;
    for (const std::vector<MarkerSample>& row : trajectories.samples) {
      for (const MarkerSample& sample : row) {
        const Eigen::Vector3d position =
            sample.valid ? sample.position_mm : Eigen::Vector3d::Zero();
        data.F32(static_cast<float>(position.x()));
        data.F32(static_cast<float>(position.y()));
        data.F32(static_cast<float>(position.z()));
        data.F32(ResidualWord(sample));
      }
    }
    data.PadToBlock();
    out.write(reinterpret_cast<const char*>(data.bytes().data()), data.size());
  });
}

MarkerTrajectories ReadC3d(const std::filesystem::path& path) {
  const std::string source = path.string();
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw BadInput(source, "cannot be opened", "check the path");
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(stream)),
                                   std::istreambuf_iterator<char>());
  ByteReader reader(bytes, source);
  if (bytes.size() < 2 * kBlockBytes || reader.U8(1) != kKey) {
    throw BadInput(source, "is not a C3D file (no 0x50 key in the header)");
  }
  const int parameter_block = reader.U8(0);
  const size_t parameter_start = static_cast<size_t>(parameter_block - 1) * kBlockBytes;
  const uint8_t processor = reader.U8(parameter_start + 3);
  if (processor != kProcessorIntel && processor != kProcessorDec && processor != kProcessorMips) {
    throw BadInput(source, "unknown processor type " + std::to_string(processor) +
                               " in the parameter section (expected 84, 85 or 86)");
  }
  reader.SetProcessor(processor);
  const ParameterTable table = ReadParameters(reader, parameter_start);

  const int points = static_cast<int>(Number(reader, table, "POINT:USED").value_or(reader.U16(2)));
  const double scale = Number(reader, table, "POINT:SCALE").value_or(reader.F32(12));
  const double rate = Number(reader, table, "POINT:RATE").value_or(reader.F32(20));
  const int data_start =
      static_cast<int>(reader.U16(16)) > 0
          ? reader.U16(16)
          : static_cast<int>(Number(reader, table, "POINT:DATA_START").value_or(0));
  int frames = static_cast<int>(reader.U16(8)) - static_cast<int>(reader.U16(6)) + 1;
  if (const RawParameter* end = Find(table, "TRIAL:ACTUAL_END_FIELD");
      end != nullptr && end->type == 2 && !end->dimensions.empty() && end->dimensions[0] == 2) {
    const int start_field = reader.U16(Find(table, "TRIAL:ACTUAL_START_FIELD") != nullptr
                                           ? Find(table, "TRIAL:ACTUAL_START_FIELD")->data_offset
                                           : end->data_offset);
    const int end_field = reader.U16(end->data_offset) | (reader.U16(end->data_offset + 2) << 16);
    frames = std::max(frames, end_field - start_field + 1);
  }
  const int analog_per_frame = reader.U16(4);
  if (points < 0 || frames < 0 || data_start < 1) {
    throw BadInput(source, "has an inconsistent header (points " + std::to_string(points) +
                               ", frames " + std::to_string(frames) + ")");
  }

  MarkerTrajectories trajectories;
  trajectories.rate_hz = rate > 0 ? rate : 1.0;
  for (const std::string key :
       {"POINT:LABELS", "POINT:LABELS2", "POINT:LABELS3", "POINT:LABELS4"}) {
    if (const RawParameter* labels = Find(table, key)) {
      for (const std::string& label : Strings(reader, *labels))
        trajectories.labels.push_back(label);
    }
  }
  trajectories.labels.resize(points);
  for (int i = 0; i < points; ++i) {
    if (trajectories.labels[i].empty()) trajectories.labels[i] = "marker" + std::to_string(i + 1);
  }
  double to_mm = 1.0;
  if (const RawParameter* units = Find(table, "POINT:UNITS")) {
    const std::vector<std::string> text = Strings(reader, *units);
    const std::string unit = text.empty() ? "mm" : Upper(text[0]);
    if (unit == "M")
      to_mm = 1000.0;
    else if (unit == "CM")
      to_mm = 10.0;
  }

  const bool floating = scale < 0;
  const int value_bytes = floating ? 4 : 2;
  const size_t frame_bytes = static_cast<size_t>(points) * 4 * value_bytes +
                             static_cast<size_t>(analog_per_frame) * value_bytes;
  const size_t data_offset = static_cast<size_t>(data_start - 1) * kBlockBytes;
  const double residual_unit = std::abs(scale) * to_mm;
  for (int frame = 0; frame < frames; ++frame) {
    const size_t frame_offset = data_offset + frame * frame_bytes;
    if (frame_offset + frame_bytes > bytes.size()) {
      throw BadInput(source + ": frame " + std::to_string(frame + 1),
                     "is cut short: the file ends inside the 3-D data",
                     "the file was truncated; export it again");
    }
    std::vector<MarkerSample> row(points);
    for (int point = 0; point < points; ++point) {
      const size_t at = frame_offset + static_cast<size_t>(point) * 4 * value_bytes;
      double values[4];
      for (int k = 0; k < 4; ++k) {
        values[k] = floating ? reader.F32(at + k * 4) : reader.I16(at + k * 2) * scale;
      }
      // The residual word: a negative int16 marks an invalid point; its low byte is the
      // residual in units of |POINT:SCALE|.
      const auto word = static_cast<int16_t>(floating ? values[3] : reader.I16(at + 6));
      MarkerSample& sample = row[point];
      sample.valid = word >= 0;
      if (sample.valid) {
        sample.position_mm = Eigen::Vector3d(values[0], values[1], values[2]) * to_mm;
        sample.residual_mm = (word & 0xff) * residual_unit;
        if ((word & 0xff) == 0) sample.status = MarkerStatus::kFilled;
      }
    }
    trajectories.samples.push_back(std::move(row));
  }
  trajectories.Check(source);
  return trajectories;
}

}  // namespace facecap
