#pragma once

// Base64 (RFC 4648 section 4, with '=' padding) and data: URIs (RFC 2397), for the files that
// report.html carries inside itself.

#include <string>
#include <string_view>

namespace bodies {

std::string Base64Encode(std::string_view bytes);

// "data:MEDIA_TYPE;base64,..." of `bytes`.
std::string DataUri(std::string_view media_type, std::string_view bytes);

}  // namespace bodies
