#pragma once

// Small helpers for writing HTML and SVG text.

#include <string>
#include <string_view>

#include "core/markup.h"  // EscapeMarkup

namespace bodies {

// printf-style formatting into a std::string.
[[gnu::format(printf, 1, 2)]] std::string Printf(const char* format, ...);

}  // namespace bodies
