#pragma once

// Escaping text for HTML and SVG (XML) output: the tag cloud and the report.

#include <string>
#include <string_view>

namespace bodies {

// `text` with &, <, >, " and ' replaced by character references: safe as element content and
// as a quoted attribute value in HTML and SVG.
std::string EscapeMarkup(std::string_view text);

}  // namespace bodies
