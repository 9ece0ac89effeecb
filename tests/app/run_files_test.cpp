// Run-folder CSV tables and bridge addresses.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "run_files.hpp"

namespace lc::app {
namespace {

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(DropRowsAfter, KeepsRowsUpToTheStepAndDropsACutLastLine) {
  const auto path = (std::filesystem::temp_directory_path() / "lc_drop_rows_test.csv").string();
  {
    std::ofstream out(path, std::ios::trunc);
    out << "episode,global_step,x\n0,100,a\n1,250,b\n2,300,c\n3,301,d\n4,4";  // the last line was cut short
  }
  EXPECT_EQ(drop_rows_after(path, "global_step", 300), 2u);
  EXPECT_EQ(read_all(path), "episode,global_step,x\n0,100,a\n1,250,b\n2,300,c\n");
  EXPECT_EQ(drop_rows_after(path, "global_step", 300), 0u);  // nothing left to drop: the file is untouched
  EXPECT_EQ(drop_rows_after(path, "global_step", 100), 2u);
  EXPECT_EQ(read_all(path), "episode,global_step,x\n0,100,a\n");
  EXPECT_THROW(drop_rows_after(path, "no_such_column", 1), std::runtime_error);
  EXPECT_EQ(drop_rows_after(path + ".missing", "global_step", 1), 0u);
  std::filesystem::remove(path);
}

TEST(CsvTable, AppendsOnResumeAndRefusesAnotherHeader) {
  const auto path = (std::filesystem::temp_directory_path() / "lc_csv_test.csv").string();
  std::filesystem::remove(path);
  {
    CsvTable t(path, {"a", "b"});
    t.write_row({"1", "2"});
  }
  {
    CsvTable t(path, {"a", "b"});
    t.write_row({"3", "4"});
    EXPECT_THROW(t.write_row({"5"}), std::logic_error);
  }
  EXPECT_EQ(read_all(path), "a,b\n1,2\n3,4\n");
  EXPECT_THROW(CsvTable(path, {"a", "c"}), std::runtime_error);
  EXPECT_EQ(read_all(path), "a,b\n1,2\n3,4\n");  // nothing lost
}

TEST(CsvNumber, Formats) {
  EXPECT_EQ(csv_number(3.0), "3");
  EXPECT_EQ(csv_number(-0.125), "-0.125");
  EXPECT_EQ(csv_number(1.0 / 0.0), "inf");
  EXPECT_EQ(csv_number(0.0 / 0.0), "nan");
}

TEST(BridgeAddress, Parses) {
  EXPECT_EQ(parse_bridge_address("10.1.2.3:9100").host, "10.1.2.3");
  EXPECT_EQ(parse_bridge_address("localhost:9101").port, 9101);
  EXPECT_EQ(parse_bridge_address("9102").host, "127.0.0.1");
  EXPECT_THROW(parse_bridge_address("host:"), std::invalid_argument);
  EXPECT_THROW(parse_bridge_address("host:70000"), std::invalid_argument);
  EXPECT_THROW(parse_bridge_address("host:12x"), std::invalid_argument);
}

}  // namespace
}  // namespace lc::app
