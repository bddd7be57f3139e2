#pragma once
/// Bytes for logs and web pages: an Image as PNG in memory, and base64 (RFC 4648, with padding).

#include <string>
#include <string_view>

#include "g2p/core/canvas.h"

namespace g2p {

/// The PNG file of `image` (1, 3 or 4 channels) as bytes. Throws g2p::Error on a malformed image.
std::string EncodePng(const Image& image);

/// Standard base64 with '=' padding (what JSON messages and data: URLs carry).
std::string Base64(std::string_view bytes);

}  // namespace g2p
