// Run-folder CSV tables and bridge addresses.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "run/run_files.hpp"
#include "temp_dir.hpp"

namespace lc::app {
namespace {

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(DropRowsAfter, KeepsRowsUpToTheStepAndDropsACutLastLine) {
  const auto path = (lc::test::process_temp_dir() / "lc_drop_rows_test.csv").string();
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
  const auto path = (lc::test::process_temp_dir() / "lc_csv_test.csv").string();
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

TEST(CsvTable, ExtendsTheHeaderOfAnOlderFileAndPadsItsRows) {
  const auto path = (lc::test::process_temp_dir() / "lc_csv_extend_test.csv").string();
  {
    std::ofstream out(path, std::ios::trunc);
    out << "a,b\n1,2\n3,4\n";  // written before column c existed
  }
  {
    CsvTable t(path, {"a", "b", "c"});
    t.write_row({"5", "6", "7"});
  }
  EXPECT_EQ(read_all(path), "a,b,c\n1,2,nan\n3,4,nan\n5,6,7\n");
  EXPECT_EQ(extend_csv_columns(path, {"a", "b", "c"}), 0u) << "already extended: untouched";
  EXPECT_EQ(extend_csv_columns(path, {"a", "x", "c", "d"}), 0u) << "not a prefix: untouched";
  EXPECT_THROW(CsvTable(path, {"a", "x", "c", "d"}), std::runtime_error);
  EXPECT_EQ(extend_csv_columns(path, {"a", "b"}), 0u) << "fewer columns: untouched";
  EXPECT_EQ(extend_csv_columns(path + ".missing", {"a"}), 0u);
  // merge_csv_rows (eval.csv) extends too, then replaces by key.
  EXPECT_EQ(merge_csv_rows(path, {"a", "b", "c", "d"}, {{"3", "9", "9", "9"}}, 1),
            (CsvRows{{"1", "2", "nan", "nan"}, {"5", "6", "7", "nan"}, {"3", "9", "9", "9"}}));
  std::filesystem::remove(path);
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
