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
  // Opens path; appends when it exists with the same header (resume), else writes the header.
  // Throws std::runtime_error naming the file if it cannot be opened or its header differs.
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
