#pragma once

// Small helpers for writing HTML and SVG text.

#include <string>
#include <string_view>

namespace bodies {

// `text` with &, <, >, " and ' replaced by character references: safe as element content and
// as a quoted attribute value in HTML and SVG.
std::string EscapeMarkup(std::string_view text);

// printf-style formatting into a std::string.
[[gnu::format(printf, 1, 2)]] std::string Printf(const char* format, ...);

}  // namespace bodies
