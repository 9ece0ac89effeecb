#include "run_files.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace lc::app {

namespace {
std::string join(const std::vector<std::string>& items) {
  std::string s;
  for (std::size_t i = 0; i < items.size(); ++i) s += (i ? "," : "") + items[i];
  return s;
}
}  // namespace

std::size_t extend_csv_columns(const std::string& path, const std::vector<std::string>& columns) {
  std::ifstream in(path);
  if (!in) return 0;
  std::string header;
  if (!std::getline(in, header) || header.empty()) return 0;
  const auto old_columns = split_csv_line(header);
  if (old_columns.size() >= columns.size() || !std::equal(old_columns.begin(), old_columns.end(), columns.begin()))
    return 0;
  std::string padding;
  for (std::size_t i = old_columns.size(); i < columns.size(); ++i) padding += std::string(",") + kMissingCsvValue;
  std::string text = join(columns) + "\n", line;
  std::size_t padded = 0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const bool complete = !in.eof();  // a last line cut short (a killed writer) is dropped, as drop_rows_after does
    if (!complete) break;
    text += line + padding + "\n";
    ++padded;
  }
  in.close();
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + tmp);
  }
  std::filesystem::rename(tmp, path);
  return padded;
}

CsvTable::CsvTable(const std::string& path, std::vector<std::string> columns)
    : path_(path), columns_(std::move(columns)) {
  extend_csv_columns(path_, columns_);
  const std::string header = join(columns_);
  bool append = false;
  if (std::filesystem::exists(path_) && std::filesystem::file_size(path_) > 0) {
    std::ifstream in(path_);
    std::string first;
    std::getline(in, first);
    if (first != header)
      throw std::runtime_error(path_ + ": existing file has a different header; refusing to append");
    append = true;
  }
  out_.open(path_, append ? std::ios::app : std::ios::trunc);
  if (!out_) throw std::runtime_error("cannot open " + path_ + " for writing");
  if (!append) out_ << header << "\n" << std::flush;
}

void CsvTable::write_row(const std::vector<std::string>& values) {
  if (values.size() != columns_.size())
    throw std::logic_error(path_ + ": row has " + std::to_string(values.size()) + " values for " +
                           std::to_string(columns_.size()) + " columns");
  out_ << join(values) << "\n" << std::flush;
}

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  for (char ch : line) {
    if (ch == ',') {
      out.push_back(field);
      field.clear();
    } else {
      field.push_back(ch);
    }
  }
  out.push_back(field);
  return out;
}

CsvRows merge_csv_rows(const std::string& path, const std::vector<std::string>& columns, const CsvRows& new_rows,
                       std::size_t key_columns) {
  auto key = [&](const std::vector<std::string>& row) {
    return std::vector<std::string>(row.begin(), row.begin() + static_cast<long>(std::min(key_columns, row.size())));
  };
  CsvRows merged;
  extend_csv_columns(path, columns);
  if (std::filesystem::exists(path)) {
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);
    if (line != join(columns)) throw std::runtime_error(path + ": existing file has a different header; not merging");
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      auto row = split_csv_line(line);
      bool replaced = false;
      for (const auto& n : new_rows) replaced = replaced || key(n) == key(row);
      if (!replaced) merged.push_back(std::move(row));
    }
  }
  for (const auto& n : new_rows) {
    if (n.size() != columns.size()) throw std::logic_error(path + ": merged row has the wrong number of values");
    merged.push_back(n);
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << join(columns) << "\n";
    for (const auto& row : merged) out << join(row) << "\n";
    if (!out) throw std::runtime_error("cannot write " + tmp);
  }
  std::filesystem::rename(tmp, path);
  return merged;
}

std::size_t drop_rows_after(const std::string& path, const std::string& step_column, std::uint64_t max_step) {
  std::ifstream in(path);
  if (!in) return 0;
  std::string header;
  if (!std::getline(in, header)) return 0;
  const auto names = split_csv_line(header);
  const auto col = std::find(names.begin(), names.end(), step_column);
  if (col == names.end()) throw std::runtime_error(path + ": no column " + step_column);
  const auto k = static_cast<std::size_t>(col - names.begin());
  std::string kept = header + "\n", line;
  std::size_t dropped = 0;
  while (std::getline(in, line)) {
    const bool complete = !in.eof();  // the last line of a killed writer has no newline
    const auto f = split_csv_line(line);
    bool keep = complete && f.size() == names.size();
    if (keep) {
      try {
        keep = std::stoull(f[k]) <= max_step;
      } catch (const std::exception&) {
        keep = false;
      }
    }
    if (keep)
      kept += line + "\n";
    else
      ++dropped;
  }
  in.close();
  if (dropped == 0) return 0;
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << kept;
    if (!out) throw std::runtime_error("cannot write " + tmp);
  }
  std::filesystem::rename(tmp, path);
  return dropped;
}

std::string csv_number(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  if (std::floor(x) == x && std::abs(x) < 1e15) return std::to_string(static_cast<long long>(x));
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", x);
  return buf;
}

BridgeAddress parse_bridge_address(const std::string& text) {
  BridgeAddress a;
  const auto colon = text.rfind(':');
  const std::string port_text = colon == std::string::npos ? text : text.substr(colon + 1);
  a.host = colon == std::string::npos ? "127.0.0.1" : text.substr(0, colon);
  try {
    std::size_t used = 0;
    a.port = std::stoi(port_text, &used);
    if (used != port_text.size()) throw std::invalid_argument("trailing characters");
  } catch (const std::exception&) {
    throw std::invalid_argument("bridge address '" + text + "': expected host:port");
  }
  if (a.port <= 0 || a.port > 65535 || a.host.empty())
    throw std::invalid_argument("bridge address '" + text + "': port must be in 1..65535 and host non-empty");
  return a;
}

}  // namespace lc::app
