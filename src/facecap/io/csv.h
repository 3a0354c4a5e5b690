#pragma once

// CSV files of facecap (DESIGN.md, Contracts): truth files of simulated takes and every output
// table (markers.csv, head_pose.csv, ...). A header row names the columns (with their units),
// then one row per record. Numbers are written in the shortest form that reads back to the same
// double (std::to_chars), so a file read back gives exactly the numbers written. Fields holding a
// comma, a quote or a line break are quoted as RFC 4180 says.

#include <concepts>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "facecap/util/atomic_file.h"

namespace facecap {

// One field, formatted when constructed: integers as integers, bool as 1 / 0, floating point in
// the shortest round-trip form ("nan", "inf" for non-finite values), text as given.
class CsvField {
 public:
  template <std::integral T>
  CsvField(T value) {  // NOLINT(google-explicit-constructor): rows read as {frame, time, name}.
    if constexpr (std::same_as<T, bool>) {
      text_ = value ? "1" : "0";
    } else {
      text_ = std::to_string(value);
    }
  }
  template <std::floating_point T>
  CsvField(T value) : text_(FormatDouble(static_cast<double>(value))) {}  // NOLINT
  CsvField(std::string_view text) : text_(text) {}                        // NOLINT
  CsvField(const char* text) : text_(text) {}                             // NOLINT
  CsvField(const std::string& text) : text_(text) {}                      // NOLINT

  const std::string& text() const { return text_; }
  static std::string FormatDouble(double value);

 private:
  std::string text_;
};

// Writes a CSV file atomically: rows go to a temporary file that is renamed into place by Close().
// A writer destroyed without Close() (an error, an interrupted run) leaves no file behind.
class CsvWriter {
 public:
  CsvWriter(std::filesystem::path path, std::vector<std::string> header);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  // Throws facecap::Error (kFailure) when the number of fields differs from the header's.
  void AddRow(std::initializer_list<CsvField> fields);
  void AddRow(const std::vector<CsvField>& fields);
  void Close();

  const std::filesystem::path& path() const { return file_.path(); }
  int64_t rows_written() const { return rows_; }

 private:
  void WriteFields(const CsvField* begin, const CsvField* end);

  AtomicFile file_;
  size_t columns_;
  std::ofstream stream_;
  int64_t rows_ = 0;
  bool closed_ = false;
};

// A CSV file read whole. Accessors throw facecap::Error (kBadInput) naming the file, the line and
// the column when a value is missing or not a number.
struct CsvTable {
  std::filesystem::path path;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  // Index of the column called `name`; throws naming the file and the columns it has.
  int Column(std::string_view name) const;
  bool HasColumn(std::string_view name) const;
  const std::string& Text(size_t row, int column) const;
  double Number(size_t row, int column) const;
  int64_t Integer(size_t row, int column) const;
};

// Reads a CSV file written by CsvWriter (or any RFC 4180 file with a header row). Throws
// facecap::Error (kBadInput) when the file is missing, empty or a row has the wrong number of
// fields (naming the line).
CsvTable ReadCsv(const std::filesystem::path& path);

}  // namespace facecap
