#include "core/util/delimited.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/util/config_error.h"

namespace birdseye::util {
namespace {

std::string Write(const std::string& name, const std::string& text) {
  const auto path = (std::filesystem::path(testing::TempDir()) / name).string();
  std::ofstream(path) << text;
  return path;
}

TEST(SplitLine, CommasKeepEmptyCellsWhitespaceRunsDoNot) {
  EXPECT_EQ(SplitLine("p1,100,1,1,,,", Split::kComma), (std::vector<std::string>{"p1", "100", "1", "1", "", "", ""}));
  EXPECT_EQ(SplitLine(" a , b ", Split::kComma), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(SplitLine("  1.5 \t2  3 ", Split::kWhitespace), (std::vector<std::string>{"1.5", "2", "3"}));
  EXPECT_EQ(SplitLine("1 2,3", Split::kAuto), (std::vector<std::string>{"1 2", "3"}));
  EXPECT_EQ(SplitLine("1 2 3", Split::kAuto), (std::vector<std::string>{"1", "2", "3"}));
  EXPECT_EQ(SplitLine("{\"a\": 1, \"b\": 2}", Split::kNone), (std::vector<std::string>{"{\"a\": 1, \"b\": 2}"}));
}

TEST(ParseNumber, WholeFiniteNumbersOnly) {
  double v = 0;
  EXPECT_TRUE(ParseNumber("-1.25e-3", &v));
  EXPECT_EQ(v, -1.25e-3);
  for (const char* bad : {"", "abc", "1.0x", " 1", "1 ", "nan", "inf", "1e999"}) EXPECT_FALSE(ParseNumber(bad, &v)) << bad;
}

TEST(ReadDelimited, SkipsCommentsAndBlankLinesKeepsLineNumbersAndFindsTheHeader) {
  const auto path = Write("delimited_a.csv", "# surveyed\n\n   \nname,tag,x\r\n  # indented comment\np1,100,1.5\np2,101,2\n");
  DelimitedOptions o;
  o.header_column = 1;
  const auto f = ReadDelimited(path, o);
  EXPECT_EQ(f.header, (std::vector<std::string>{"name", "tag", "x"}));
  EXPECT_EQ(f.header_line, 4);
  ASSERT_EQ(f.rows.size(), 2u);
  EXPECT_EQ(f.rows[0].line, 6);
  EXPECT_EQ(f.rows[1].line, 7);
  EXPECT_EQ(f.rows[1].cells, (std::vector<std::string>{"p2", "101", "2"}));
  EXPECT_EQ(f.rows[1].Where(), "line 7");
  EXPECT_EQ(NumberCell(f, f.rows[0], 2, "x"), 1.5);
}

TEST(ReadDelimited, ANumericFirstRowIsDataAndOnlyTheFirstRowCanBeAHeader) {
  const auto path = Write("delimited_b.txt", "1 2 3\nt x y\n");
  DelimitedOptions o;
  o.header_column = 0;
  const auto f = ReadDelimited(path, o);
  EXPECT_TRUE(f.header.empty());
  EXPECT_EQ(f.header_line, 0);
  ASSERT_EQ(f.rows.size(), 2u);
  try {
    NumberCell(f, f.rows[1], 0, "t");
    FAIL() << "a header after data is a bad row";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": line 2 column t: expected a number, got 't'");
  }
  // Without a header column every row is data; a missing cell is named too.
  const auto g = ReadDelimited(Write("delimited_c.csv", "a,b\n"), {});
  ASSERT_EQ(g.rows.size(), 1u);
  EXPECT_THROW(NumberCell(g, g.rows[0], 5, "z"), ConfigError);
}

TEST(ParseDelimited, TextInMemoryReadsAsTheSameFile) {
  const std::string text = "# c\r\nname,tag\r\n\n p1, 7\np2,8,\n";
  DelimitedOptions o;
  o.header_column = 1;
  const auto from_file = ReadDelimited(Write("same.csv", text), o);
  const auto from_text = ParseDelimited(text, o, "in memory");
  EXPECT_EQ(from_text.path, "in memory");
  EXPECT_EQ(from_text.header, from_file.header);
  EXPECT_EQ(from_text.header_line, 2);
  ASSERT_EQ(from_text.rows.size(), from_file.rows.size());
  for (size_t i = 0; i < from_text.rows.size(); ++i) {
    EXPECT_EQ(from_text.rows[i].line, from_file.rows[i].line);
    EXPECT_EQ(from_text.rows[i].cells, from_file.rows[i].cells);
  }
  EXPECT_TRUE(ParseDelimited("", o, "empty").rows.empty());
}

TEST(ReadDelimited, AnAbsentFileIsNamed) {
  try {
    ReadDelimited("/nonexistent/x.csv", {}, "positions file");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/x.csv: positions file not found or unreadable");
  }
}

}  // namespace
}  // namespace birdseye::util
