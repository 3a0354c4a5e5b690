#include "facecap/io/page_template.h"

#include <map>
#include <nlohmann/json.hpp>

#include "facecap/util/error.h"

namespace facecap {

std::string FillPageTemplate(std::string_view page_template,
                             const std::vector<std::pair<std::string, std::string_view>>& values) {
  std::map<size_t, const std::pair<std::string, std::string_view>*> at;
  for (const auto& value : values) {
    size_t position = page_template.find(value.first);
    if (position == std::string_view::npos) {
      throw Failure("page template", "has no " + value.first + " placeholder");
    }
    for (; position != std::string_view::npos;
         position = page_template.find(value.first, position + 1)) {
      at[position] = &value;
    }
  }
  std::string page;
  size_t copied = 0;
  for (const auto& [position, value] : at) {
    page.append(page_template.substr(copied, position - copied));
    page.append(value->second);
    copied = position + value->first.size();
  }
  page.append(page_template.substr(copied));
  return page;
}

std::string JsonForScript(const nlohmann::json& data) {
  std::string text = data.dump();
  for (size_t at = text.find("</"); at != std::string::npos; at = text.find("</", at)) {
    text.replace(at, 2, "<\\/");
  }
  return text;
}

}  // namespace facecap
