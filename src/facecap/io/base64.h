#pragma once

#include <string>
#include <string_view>

namespace facecap {

// RFC 4648 base64 with padding, for embedding binary data (face.glb, float arrays) in pages.
std::string Base64Encode(std::string_view bytes);

}  // namespace facecap
