#pragma once

// Self-contained pages (viewer.html, report.html) are a template with @NAME@ placeholders: the
// bundled script, the title, the take's data as JSON.

#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace facecap {

// Replaces every occurrence of each placeholder in `page_template` (facecap::Error kFailure when
// one is absent). The values are placed in one pass, so text inside a value is never taken for a
// placeholder.
std::string FillPageTemplate(std::string_view page_template,
                             const std::vector<std::pair<std::string, std::string_view>>& values);

// JSON for a <script> element: "</" is written "<\/" so that the data cannot end the element.
std::string JsonForScript(const nlohmann::json& data);

}  // namespace facecap
