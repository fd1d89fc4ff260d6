#include "core/report/table.h"

#include <cmath>
#include <cstdint>
#include <sstream>

#include <gtest/gtest.h>

namespace birdseye::report {
namespace {

Table Sample() {
  Table t({{"robot", "", Align::kLeft, 8}, {"poses"}, {"err mm", "%.1f", Align::kRight, 8}});
  t.AddRow({"r1", size_t{12}, 1.25});
  t.AddRow({"long-name", -3, 1000.0 / 3});
  return t;
}

TEST(Table, MarkdownHasAHeaderASeparatorAndOneLinePerRow) {
  EXPECT_EQ(Sample().ToMarkdown(),
            "| robot | poses | err mm |\n"
            "|---|---|---|\n"
            "| r1 | 12 | 1.2 |\n"
            "| long-name | -3 | 333.3 |\n");
  Table pipe({{"a"}});
  pipe.AddRow({"x|y"});
  EXPECT_EQ(pipe.ToMarkdown(), "| a |\n|---|\n| x\\|y |\n");
}

TEST(Table, CsvQuotesOnlyCellsThatNeedIt) {
  Table t({{"name"}, {"v"}});
  t.AddRow({"plain", 0.5});
  t.AddRow({"a,b", 2.0});
  t.AddRow({"say \"hi\"", -0.0});
  EXPECT_EQ(t.ToCsv(), "name,v\nplain,0.5\n\"a,b\",2\n\"say \"\"hi\"\"\",-0\n");
}

TEST(Table, TheDefaultNumberFormatPrintsAsAnOstreamWithPrecisionNine) {
  const std::vector<double> values = {0, 1, -2.5, 1.0 / 3, 123456789.123, 1e-12, 6.02214076e23, 0.1 + 0.2, std::nan("")};
  Table t({{"v"}});
  std::ostringstream expected;
  expected.precision(9);
  expected << "v\n";
  for (double v : values) {
    t.AddRow({v});
    expected << v << "\n";
  }
  EXPECT_EQ(t.ToCsv(), expected.str());
}

TEST(Table, TextPadsColumnsToTheirWidestCell) {
  // robot: left, at least 8 (widened to 9 by long-name); poses: right, header 5 wide; err mm:
  // right, at least 8.
  EXPECT_EQ(Sample().ToText(),
            "robot     poses   err mm\n"
            "r1           12      1.2\n"
            "long-name    -3    333.3\n");
  // A left-aligned last column carries no trailing blanks.
  Table t({{"n", "", Align::kRight, 3}, {"name", "", Align::kLeft, 10}});
  t.AddRow({int64_t{7}, "x"});
  EXPECT_EQ(t.ToText(), "  n name\n  7 x\n");
}

TEST(Table, FormatPrintsLikePrintf) {
  EXPECT_EQ(Format("%.2f +- %.3f", 1.005, 0.25), "1.00 +- 0.250");
  EXPECT_EQ(Format("%d/%d", 3, 4), "3/4");
  EXPECT_EQ(Format("%s", std::string(300, 'a').c_str()).size(), 300u);
}

TEST(Table, ARowOfTheWrongWidthIsAProgrammingError) {
  Table t({{"a"}, {"b"}});
  EXPECT_DEATH(t.AddRow({"only one"}), "a row of 1 cells in a table of 2 columns");
}

}  // namespace
}  // namespace birdseye::report
