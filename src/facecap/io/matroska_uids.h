#pragma once

// FFmpeg's Matroska muxer fills the segment and track UIDs with random numbers unless its
// bit-exact flag is set, which OpenCV's VideoWriter gives no way to set. So that the same frames
// give the same file bytes (the simulator's "same seed, same bytes"), the UIDs are replaced by
// values derived from the file's frame data and the CRC-32 elements that cover them are
// recomputed. Nothing else in the file changes.

#include <cstdint>
#include <filesystem>
#include <string>

namespace facecap {

// Rewrites `path` in place (through a temporary file renamed into place). Throws
// facecap::Error (kFailure) naming the file when it is not a Matroska file as FFmpeg writes one.
void MakeMatroskaUidsDeterministic(const std::filesystem::path& path);

// CRC-32 as Matroska's CRC-32 element uses it (IEEE 802.3, reflected, as in zlib).
uint32_t MatroskaCrc32(const uint8_t* data, size_t size);

}  // namespace facecap
