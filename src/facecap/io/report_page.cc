#include "facecap/io/report_page.h"

#include <charconv>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "facecap/io/base64.h"
#include "facecap/io/csv.h"
#include "facecap/io/page_template.h"
#include "facecap/io/web_assets.h"
#include "facecap/util/atomic_file.h"

namespace facecap {
namespace fs = std::filesystem;

namespace {

constexpr const char* kTables[] = {"frames.csv", "head_pose.csv", "muscles.csv", "eyes.csv",
                                   "markers.csv"};

bool ParseNumber(const std::string& text, double* value) {
  if (text == "nan" || text == "inf" || text == "-inf") {
    *value = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  const char* end = text.data() + text.size();
  const auto [stop, error] = std::from_chars(text.data(), end, *value);
  return error == std::errc() && stop == end;
}

// A table as {header, columns: {name: [values]}}: numbers where every field of the column is a
// number or empty (empty and non-finite become null), text otherwise.
nlohmann::json TableJson(const CsvTable& table) {
  nlohmann::json columns = nlohmann::json::object();
  for (size_t c = 0; c < table.header.size(); ++c) {
    nlohmann::json numbers = nlohmann::json::array();
    bool numeric = true;
    for (const std::vector<std::string>& row : table.rows) {
      double value = 0;
      if (row[c].empty()) {
        numbers.push_back(nullptr);
      } else if (ParseNumber(row[c], &value)) {
        numbers.push_back(std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr));
      } else {
        numeric = false;
        break;
      }
    }
    if (numeric) {
      columns[table.header[c]] = std::move(numbers);
    } else {
      nlohmann::json texts = nlohmann::json::array();
      for (const std::vector<std::string>& row : table.rows) texts.push_back(row[c]);
      columns[table.header[c]] = std::move(texts);
    }
  }
  return {{"header", table.header}, {"columns", columns}};
}

nlohmann::json TablesIn(const fs::path& dir) {
  nlohmann::json tables = nlohmann::json::object();
  if (dir.empty()) return tables;
  for (const char* name : kTables) {
    if (fs::is_regular_file(dir / name)) tables[name] = TableJson(ReadCsv(dir / name));
  }
  return tables;
}

nlohmann::json Stills(const fs::path& video_path, const std::vector<ReportStill>& stills) {
  nlohmann::json list = nlohmann::json::array();
  if (stills.empty() || !fs::is_regular_file(video_path)) return list;
  cv::VideoCapture video(video_path.string());
  cv::Mat frame;
  std::vector<uchar> jpeg;
  for (const ReportStill& still : stills) {
    video.set(cv::CAP_PROP_POS_FRAMES, still.frame);
    if (!video.read(frame)) continue;
    cv::imencode(".jpg", frame, jpeg, {cv::IMWRITE_JPEG_QUALITY, 85});
    list.push_back({{"frame", still.frame},
                    {"caption", still.caption},
                    {"jpeg", Base64Encode(std::string_view(
                                 reinterpret_cast<const char*>(jpeg.data()), jpeg.size()))}});
  }
  return list;
}

}  // namespace

fs::path WriteReportPage(const ReportPageInput& input) {
  nlohmann::json data;
  data["tables"] = TablesIn(input.result_dir);
  data["truth"] = TablesIn(input.truth_dir);
  const fs::path summary_path = input.result_dir / "summary.json";
  data["summary"] = nlohmann::json::object();
  if (fs::is_regular_file(summary_path)) {
    std::ifstream stream(summary_path);
    data["summary"] = nlohmann::json::parse(stream, nullptr, /*allow_exceptions=*/false);
    if (data["summary"].is_discarded()) data["summary"] = nlohmann::json::object();
  }
  data["stills"] = Stills(input.result_dir / "face.mp4", input.stills);

  const std::string data_text = JsonForScript(data);
  const std::string page = FillPageTemplate(
      web_assets::kReportHtml,
      {{"@SCRIPT@", web_assets::kReportScript}, {"@TITLE@", input.title}, {"@DATA@", data_text}});
  const fs::path path = input.result_dir / "report.html";
  WriteFileAtomically(path, [&](std::ostream& out) { out << page; });
  return path;
}

}  // namespace facecap
