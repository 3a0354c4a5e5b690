#pragma once

// The web pages' templates and scripts, embedded into the binary at build time from web/
// (web/tools/embed-assets.mjs), so that facecap writes self-contained pages wherever it runs.

#include <string_view>

namespace facecap::web_assets {

extern const std::string_view kViewerHtml;    // web/viewer/viewer.html
extern const std::string_view kViewerScript;  // web/viewer/viewer.js bundled with three.js
extern const std::string_view kReportHtml;    // web/report/report.html
extern const std::string_view kReportScript;  // web/report/report.js

}  // namespace facecap::web_assets
