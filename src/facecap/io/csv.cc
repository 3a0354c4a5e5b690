#include "facecap/io/csv.h"

#include <charconv>
#include <cmath>
#include <sstream>
#include <system_error>

#include "facecap/util/error.h"

namespace facecap {
namespace fs = std::filesystem;

namespace {

bool NeedsQuotes(const std::string& text) {
  return text.find_first_of(",\"\r\n") != std::string::npos;
}

void WriteField(std::ostream& stream, const std::string& text) {
  if (!NeedsQuotes(text)) {
    stream << text;
    return;
  }
  stream << '"';
  for (char c : text) {
    if (c == '"') stream << '"';
    stream << c;
  }
  stream << '"';
}

// "data.csv: line 12, column 'x_mm'": line numbers count the header as line 1.
std::string Where(const CsvTable& table, size_t row, int column) {
  std::string where = table.path.string() + ": line " + std::to_string(row + 2);
  if (column >= 0 && column < static_cast<int>(table.header.size())) {
    where += ", column '" + table.header[column] + "'";
  }
  return where;
}

// Splits the records of an RFC 4180 text: quoted fields may hold commas, quotes ("") and line
// breaks. Returns the records with the line each one starts on.
std::vector<std::pair<int, std::vector<std::string>>> ParseRecords(const std::string& text,
                                                                   const fs::path& path) {
  std::vector<std::pair<int, std::vector<std::string>>> records;
  std::vector<std::string> fields;
  std::string field;
  bool in_quotes = false;
  bool record_open = false;
  int line = 1;
  int record_line = 1;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_quotes) {
      if (c == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          in_quotes = false;
        }
      } else {
        if (c == '\n') ++line;
        field += c;
      }
      continue;
    }
    if (!record_open) {
      record_open = true;
      record_line = line;
    }
    if (c == '"' && field.empty()) {
      in_quotes = true;
    } else if (c == ',') {
      fields.push_back(std::move(field));
      field.clear();
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      fields.push_back(std::move(field));
      field.clear();
      records.emplace_back(record_line, std::move(fields));
      fields.clear();
      record_open = false;
      ++line;
    } else {
      field += c;
    }
  }
  if (in_quotes) {
    throw BadInput(path.string() + ": line " + std::to_string(record_line),
                   "a quoted field is not closed before the end of the file",
                   "the file is truncated or not a CSV file");
  }
  if (record_open) {
    fields.push_back(std::move(field));
    records.emplace_back(record_line, std::move(fields));
  }
  return records;
}

}  // namespace

std::string CsvField::FormatDouble(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

CsvWriter::CsvWriter(fs::path path, std::vector<std::string> header)
    : file_(std::move(path)), columns_(header.size()) {
  stream_.open(file_.temporary_path(), std::ios::binary | std::ios::trunc);
  if (!stream_) {
    throw Failure(file_.path().string(), "cannot open for writing",
                  "check that the folder exists and is writable");
  }
  std::vector<CsvField> fields(header.begin(), header.end());
  WriteFields(fields.data(), fields.data() + fields.size());
  rows_ = 0;
}

CsvWriter::~CsvWriter() {
  if (!closed_) stream_.close();  // AtomicFile removes the temporary file.
}

void CsvWriter::AddRow(std::initializer_list<CsvField> fields) {
  WriteFields(fields.begin(), fields.end());
}

void CsvWriter::AddRow(const std::vector<CsvField>& fields) {
  WriteFields(fields.data(), fields.data() + fields.size());
}

void CsvWriter::WriteFields(const CsvField* begin, const CsvField* end) {
  if (closed_) throw Failure(file_.path().string(), "row added after Close()");
  if (static_cast<size_t>(end - begin) != columns_) {
    throw Failure(file_.path().string() + ": row " + std::to_string(rows_ + 1),
                  "has " + std::to_string(end - begin) + " fields, the header has " +
                      std::to_string(columns_));
  }
  for (const CsvField* field = begin; field != end; ++field) {
    if (field != begin) stream_ << ',';
    WriteField(stream_, field->text());
  }
  stream_ << '\n';
  ++rows_;
}

void CsvWriter::Close() {
  if (closed_) return;
  stream_.flush();
  const bool good = static_cast<bool>(stream_);
  stream_.close();
  closed_ = true;
  if (!good) throw Failure(file_.path().string(), "write failed", "check the free disk space");
  file_.Commit();
}

int CsvTable::Column(std::string_view name) const {
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  std::string columns;
  for (const std::string& column : header) columns += (columns.empty() ? "" : ",") + column;
  throw BadInput(path.string(),
                 "has no column '" + std::string(name) + "' (it has " + columns + ")",
                 "check that the file is the one expected and was written by this facecap");
}

bool CsvTable::HasColumn(std::string_view name) const {
  for (const std::string& column : header) {
    if (column == name) return true;
  }
  return false;
}

const std::string& CsvTable::Text(size_t row, int column) const {
  if (row >= rows.size() || column < 0 || column >= static_cast<int>(rows[row].size())) {
    throw BadInput(Where(*this, row, column), "no such field");
  }
  return rows[row][column];
}

double CsvTable::Number(size_t row, int column) const {
  const std::string& text = Text(row, column);
  // strtod accepts "nan" and "inf" as written by CsvField; from_chars does too but not "+1".
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size()) {
    throw BadInput(Where(*this, row, column), "'" + text + "' is not a number");
  }
  return value;
}

int64_t CsvTable::Integer(size_t row, int column) const {
  const std::string& text = Text(row, column);
  int64_t value = 0;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || result.ec != std::errc() || result.ptr != text.data() + text.size()) {
    throw BadInput(Where(*this, row, column), "'" + text + "' is not an integer");
  }
  return value;
}

CsvTable ReadCsv(const fs::path& path) {
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw BadInput(path.string(), "cannot be opened", "check the path");
  std::ostringstream content;
  content << stream.rdbuf();
  auto records = ParseRecords(content.str(), path);
  if (records.empty()) {
    throw BadInput(path.string(), "is empty (no header row)", "the file is truncated");
  }
  CsvTable table;
  table.path = path;
  table.header = std::move(records.front().second);
  for (size_t i = 1; i < records.size(); ++i) {
    auto& [line, fields] = records[i];
    if (fields.size() != table.header.size()) {
      throw BadInput(path.string() + ": line " + std::to_string(line),
                     "has " + std::to_string(fields.size()) + " fields, the header has " +
                         std::to_string(table.header.size()),
                     "the file is truncated or was edited by hand");
    }
    table.rows.push_back(std::move(fields));
  }
  return table;
}

}  // namespace facecap
