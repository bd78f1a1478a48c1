#pragma once
// Internal: the viewer's files compiled into the library (cmake/embed_files.cmake).
#include <string_view>

namespace armplan::detail {
std::string_view threeJs();          ///< Debian libjs-three's three.min.js (r111)
std::string_view orbitControlsJs();  ///< its examples/js/controls/OrbitControls.js
std::string_view viewerPage();       ///< src/scenario/viewer/view.html (the page, no data)
std::string_view viewerJs();         ///< src/scenario/viewer/viewer.js
}  // namespace armplan::detail
