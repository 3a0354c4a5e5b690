#include "facecap/io/csv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "facecap/util/error.h"

namespace facecap {
namespace {
namespace fs = std::filesystem;

fs::path TestDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("facecap_csv_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(CsvTest, NumbersReadBackExactly) {
  const fs::path path = TestDir("exact") / "values.csv";
  std::mt19937_64 rng(7);
  std::vector<double> values;
  for (int i = 0; i < 1000; ++i) {
    // Random bit patterns cover every exponent; skip the non-finite ones.
    uint64_t bits = rng();
    double value;
    std::memcpy(&value, &bits, sizeof(value));
    if (std::isfinite(value)) values.push_back(value);
  }
  values.push_back(0.1);
  values.push_back(-0.0);
  values.push_back(std::numeric_limits<double>::denorm_min());
  {
    CsvWriter writer(path, {"index", "value_mm"});
    for (size_t i = 0; i < values.size(); ++i) writer.AddRow({static_cast<int64_t>(i), values[i]});
    writer.Close();
  }
  const CsvTable table = ReadCsv(path);
  ASSERT_EQ(table.rows.size(), values.size());
  const int column = table.Column("value_mm");
  for (size_t i = 0; i < values.size(); ++i) {
    EXPECT_EQ(table.Integer(i, 0), static_cast<int64_t>(i));
    const double read = table.Number(i, column);
    EXPECT_EQ(std::memcmp(&read, &values[i], sizeof(double)), 0) << values[i];
  }
}

TEST(CsvTest, TextWithCommasQuotesAndNewlinesRoundTrips) {
  const fs::path path = TestDir("quotes") / "events.csv";
  const std::vector<std::string> texts = {"plain", "a,b", "say \"hi\"", "two\nlines", ""};
  {
    CsvWriter writer(path, {"frame", "detail", "visible"});
    for (size_t i = 0; i < texts.size(); ++i) writer.AddRow({i, texts[i], i % 2 == 0});
    writer.Close();
  }
  const CsvTable table = ReadCsv(path);
  ASSERT_EQ(table.rows.size(), texts.size());
  for (size_t i = 0; i < texts.size(); ++i) {
    EXPECT_EQ(table.Text(i, table.Column("detail")), texts[i]);
    EXPECT_EQ(table.Integer(i, table.Column("visible")), i % 2 == 0 ? 1 : 0);
  }
}

TEST(CsvTest, NonFiniteNumbersRoundTrip) {
  const fs::path path = TestDir("nan") / "nan.csv";
  {
    CsvWriter writer(path, {"a", "b"});
    writer.AddRow({std::nan(""), -std::numeric_limits<double>::infinity()});
    writer.Close();
  }
  const CsvTable table = ReadCsv(path);
  EXPECT_TRUE(std::isnan(table.Number(0, 0)));
  EXPECT_EQ(table.Number(0, 1), -std::numeric_limits<double>::infinity());
}

TEST(CsvTest, UnclosedWriterLeavesNoFile) {
  const fs::path dir = TestDir("atomic");
  {
    CsvWriter writer(dir / "markers.csv", {"frame"});
    writer.AddRow({1});
  }
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(CsvTest, WrongFieldCountIsRejected) {
  const fs::path dir = TestDir("count");
  CsvWriter writer(dir / "rows.csv", {"a", "b"});
  EXPECT_THROW(writer.AddRow({1}), Error);

  std::ofstream(dir / "bad.csv") << "a,b\n1,2\n3\n";
  try {
    ReadCsv(dir / "bad.csv");
    FAIL() << "a short row must be rejected";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("line 3"), std::string::npos) << error.what();
  }
}

TEST(CsvTest, BadNumberAndMissingColumnNameTheField) {
  const fs::path dir = TestDir("field");
  std::ofstream(dir / "t.csv") << "frame,x_mm\n0,abc\n";
  const CsvTable table = ReadCsv(dir / "t.csv");
  try {
    table.Number(0, table.Column("x_mm"));
    FAIL();
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("line 2, column 'x_mm'"), std::string::npos)
        << error.what();
  }
  try {
    table.Column("y_mm");
    FAIL();
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("y_mm"), std::string::npos);
    EXPECT_EQ(error.kind(), ErrorKind::kBadInput);
  }
}

}  // namespace
}  // namespace facecap
