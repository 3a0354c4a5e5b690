#include "facecap/io/matroska_uids.h"

#include <array>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "facecap/util/atomic_file.h"
#include "facecap/util/error.h"

namespace facecap {
namespace fs = std::filesystem;

namespace {

// EBML element IDs (Matroska specification).
constexpr uint32_t kSegment = 0x18538067;
constexpr uint32_t kInfo = 0x1549A966;
constexpr uint32_t kTracks = 0x1654AE6B;
constexpr uint32_t kTrackEntry = 0xAE;
constexpr uint32_t kTags = 0x1254C367;
constexpr uint32_t kTag = 0x7373;
constexpr uint32_t kTargets = 0x63C0;
constexpr uint32_t kCluster = 0x1F43B675;
constexpr uint32_t kCrc32 = 0xBF;
constexpr uint32_t kSegmentUid = 0x73A4;
constexpr uint32_t kTrackUid = 0x73C5;
constexpr uint32_t kTagTrackUid = 0x63C5;

struct Element {
  uint32_t id = 0;
  size_t header = 0;  // Offset of the element's first byte.
  size_t data = 0;    // Offset of its payload.
  size_t end = 0;     // One past its payload.
};

class Parser {
 public:
  Parser(std::vector<uint8_t>& bytes, const fs::path& path) : bytes_(bytes), path_(path) {}

  Element Read(size_t offset, size_t limit) const {
    Element element;
    element.header = offset;
    // The ID keeps its length marker; its length is given by the leading zero bits.
    const int id_length = VintLength(At(offset, limit));
    if (id_length > 4) Fail("bad element ID");
    for (int i = 0; i < id_length; ++i) element.id = (element.id << 8) | At(offset + i, limit);
    offset += id_length;
    const int size_length = VintLength(At(offset, limit));
    uint64_t size = At(offset, limit) & (0xFF >> size_length);
    for (int i = 1; i < size_length; ++i) size = (size << 8) | At(offset + i, limit);
    element.data = offset + size_length;
    element.end = element.data + size;
    // An unknown size (all ones) means "to the end of the parent".
    if (size == (uint64_t{1} << (7 * size_length)) - 1) element.end = limit;
    if (element.end > limit) Fail("an element runs past its parent (truncated file?)");
    return element;
  }

  std::vector<Element> Children(const Element& parent) const {
    std::vector<Element> children;
    for (size_t offset = parent.data; offset < parent.end;) {
      children.push_back(Read(offset, parent.end));
      offset = children.back().end;
    }
    return children;
  }

  [[noreturn]] void Fail(const std::string& what) const {
    throw Failure(path_.string(), "not a Matroska file as FFmpeg writes one: " + what);
  }

 private:
  static int VintLength(uint8_t first) {
    for (int length = 1; length <= 8; ++length) {
      if (first & (0x80 >> (length - 1))) return length;
    }
    return 9;
  }
  uint8_t At(size_t offset, size_t limit) const {
    if (offset >= limit) Fail("unexpected end of data");
    return bytes_[offset];
  }

  std::vector<uint8_t>& bytes_;
  fs::path path_;
};

// 64-bit FNV-1a.
uint64_t Fnv1a(const uint8_t* data, size_t size, uint64_t hash) {
  for (size_t i = 0; i < size; ++i) hash = (hash ^ data[i]) * 0x100000001B3ull;
  return hash;
}

void Put(std::vector<uint8_t>& bytes, const Element& element, uint64_t value) {
  for (size_t i = element.data; i < element.end; ++i) {
    bytes[i] = static_cast<uint8_t>(value >> (8 * ((element.end - 1 - i) % 8)));
  }
}

}  // namespace

uint32_t MatroskaCrc32(const uint8_t* data, size_t size) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t i = 0; i < size; ++i) crc = table[(crc ^ data[i]) & 0xFF] ^ (crc >> 8);
  return crc ^ 0xFFFFFFFFu;
}

void MakeMatroskaUidsDeterministic(const fs::path& path) {
  std::vector<uint8_t> bytes;
  {
    std::ifstream stream(path, std::ios::binary);
    if (!stream) throw Failure(path.string(), "cannot be read back");
    std::ostringstream content;
    content << stream.rdbuf();
    const std::string text = content.str();
    bytes.assign(text.begin(), text.end());
  }
  Parser parser(bytes, path);
  Element segment;
  for (size_t offset = 0; offset < bytes.size();) {
    const Element element = parser.Read(offset, bytes.size());
    if (element.id == kSegment) segment = element;
    offset = element.end;
  }
  if (segment.id != kSegment) parser.Fail("no Segment");
  const std::vector<Element> level1 = parser.Children(segment);

  // The new UIDs come from the frames (the clusters), so that the same frames give the same
  // file and different takes still get different segment UIDs.
  uint64_t hash = 0xCBF29CE484222325ull;
  for (const Element& element : level1) {
    if (element.id == kCluster)
      hash = Fnv1a(bytes.data() + element.header, element.end - element.header, hash);
  }
  std::map<uint64_t, uint64_t> track_uids;  // Old -> new, in order of appearance.
  auto old_value = [&](const Element& element) {
    uint64_t value = 0;
    for (size_t i = element.data; i < element.end; ++i) value = (value << 8) | bytes[i];
    return value;
  };
  auto new_track_uid = [&](uint64_t old) {
    auto found = track_uids.find(old);
    if (found != track_uids.end()) return found->second;
    // Non-zero, as the specification requires.
    const uint64_t uid =
        (Fnv1a(reinterpret_cast<const uint8_t*>(&hash), 8, track_uids.size() + 1) | 1);
    return track_uids.emplace(old, uid).first->second;
  };
  for (const Element& element : level1) {
    if (element.id == kInfo) {
      for (const Element& child : parser.Children(element)) {
        if (child.id == kSegmentUid) {
          for (size_t i = child.data; i < child.end; ++i) {
            bytes[i] =
                static_cast<uint8_t>(Fnv1a(reinterpret_cast<const uint8_t*>(&hash), 8, i) >> 24);
          }
        }
      }
    } else if (element.id == kTracks) {
      for (const Element& entry : parser.Children(element)) {
        if (entry.id != kTrackEntry) continue;
        for (const Element& child : parser.Children(entry)) {
          if (child.id == kTrackUid) Put(bytes, child, new_track_uid(old_value(child)));
        }
      }
    }
  }
  for (const Element& element : level1) {
    if (element.id != kTags) continue;
    for (const Element& tag : parser.Children(element)) {
      if (tag.id != kTag) continue;
      for (const Element& targets : parser.Children(tag)) {
        if (targets.id != kTargets) continue;
        for (const Element& child : parser.Children(targets)) {
          if (child.id == kTagTrackUid) Put(bytes, child, new_track_uid(old_value(child)));
        }
      }
    }
  }
  // A level-1 element may start with a CRC-32 of the rest of its payload (little-endian).
  for (const Element& element : level1) {
    if (element.id != kInfo && element.id != kTracks && element.id != kTags) continue;
    if (element.data >= element.end) continue;
    const Element first = parser.Read(element.data, element.end);
    if (first.id != kCrc32 || first.end - first.data != 4) continue;
    const uint32_t crc = MatroskaCrc32(bytes.data() + first.end, element.end - first.end);
    for (int i = 0; i < 4; ++i) bytes[first.data + i] = static_cast<uint8_t>(crc >> (8 * i));
  }
  WriteFileAtomically(path, [&](std::ostream& stream) {
    stream.write(reinterpret_cast<const char*>(bytes.data()),
                 static_cast<std::streamsize>(bytes.size()));
  });
}

}  // namespace facecap
