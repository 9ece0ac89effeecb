// Files of a run folder: CSV tables written row by row (flushed, appended on resume) and bridge addresses.
#pragma once

#include <cstdint>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

namespace lc::app {

// A CSV file with a fixed header; rows are flushed as they are written so a killed run keeps them.
class CsvTable {
 public:
  // Opens path; appends when it exists with the same header (resume), else writes the header. A file of an older
  // version, whose header is a prefix of columns, is first extended (extend_csv_columns).
  // Throws std::runtime_error naming the file if it cannot be opened or its header differs otherwise.
  CsvTable(const std::string& path, std::vector<std::string> columns);
  // Writes one row; values must match the columns in number (throws std::logic_error otherwise).
  void write_row(const std::vector<std::string>& values);
  // Column names.
  const std::vector<std::string>& columns() const { return columns_; }

 private:
  std::string path_;
  std::vector<std::string> columns_;
  std::ofstream out_;
};

// Rows of a CSV table as strings.
using CsvRows = std::vector<std::vector<std::string>>;

// The fields of one CSV line (split at every comma; no quoting, as in every CSV the project writes).
std::vector<std::string> split_csv_line(const std::string& line);

// The value extend_csv_columns gives an older row in a column it did not have.
inline constexpr const char* kMissingCsvValue = "nan";

// When the CSV file at path has a header that is a strict prefix of columns (written before columns were appended),
// rewrites it atomically with the full header and every row padded with kMissingCsvValue. Returns the rows padded;
// 0 (file untouched) when it is missing, empty, or its header is columns or not a prefix of them.
std::size_t extend_csv_columns(const std::string& path, const std::vector<std::string>& columns);

// Merges new_rows into the CSV file at path (created when missing): old rows whose first key_columns
// values equal a new row's are replaced, the others kept; written atomically (temporary file, rename). A file of an
// older version, whose header is a prefix of columns, is extended first (extend_csv_columns).
// Returns all rows now in the file. Throws std::runtime_error naming the file when its header differs otherwise.
CsvRows merge_csv_rows(const std::string& path, const std::vector<std::string>& columns, const CsvRows& new_rows,
                       std::size_t key_columns);

// Rewrites the CSV file at path (atomically) without the rows whose step_column exceeds max_step, and
// without a last line cut short (a killed writer). Returns the rows dropped; 0 when the file is missing.
std::size_t drop_rows_after(const std::string& path, const std::string& step_column, std::uint64_t max_step);

// Formats a number for CSV: integers as such, others with 6 significant digits, inf/nan as "inf"/"nan".
std::string csv_number(double x);

// A bridge address "host:port".
struct BridgeAddress {
  std::string host;  // e.g. 127.0.0.1
  int port = 0;      // TCP port
};

// Parses "host:port" or "port" (host 127.0.0.1); throws std::invalid_argument naming the text.
BridgeAddress parse_bridge_address(const std::string& text);

}  // namespace lc::app
