#pragma once
// The viewer's assets, compiled in from pipeline/viewer (template/ and vendor/) by embed.cmake.
#include <string_view>

namespace gapf::viewer {

std::string_view templateHtml();   // template/viewer.html with @GAPF_...@ placeholders
std::string_view threeModule();    // vendor/three.module.min.js (three r160, npm "three" 0.160.1)
std::string_view orbitControls();  // vendor/OrbitControls.js (examples/jsm/controls of the same release)
std::string_view threeLicense();   // vendor/LICENSE-three (MIT)

}  // namespace gapf::viewer
