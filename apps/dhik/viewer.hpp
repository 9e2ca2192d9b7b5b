#pragma once
// The viewer's page, embedded at build time (apps/dhik/CMakeLists.txt): web/src/page.html, and
// web/src/*.js with three.js bundled by esbuild. Defined only when DHIK_HAVE_VIEWER is 1.

#include <string>

namespace dhik::cli {
const std::string& viewer_page_html();
const std::string& viewer_bundle_js();
}  // namespace dhik::cli
