#pragma once

// The script of report.html's 3D view: viewer/viewer.js bundled with three.js, minified, one
// immediately invoked function that the page inlines in a <script> element (it contains neither
// "</script" nor "<!--"). Generated at build time by viewer/build_viewer.mjs (npm: three,
// esbuild); see src/report/CMakeLists.txt.

#include <string_view>

namespace bodies {

std::string_view ReportViewerScript();

}  // namespace bodies
