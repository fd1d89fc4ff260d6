#include "core/util/number_lists.h"

#include <gtest/gtest.h>

#include "core/util/config_error.h"

namespace birdseye::util {
namespace {

TEST(Lists, NumbersAndWholeNumbers) {
  EXPECT_EQ(ParseNumberList("--tags", "0.16,0.13"), (std::vector<double>{0.16, 0.13}));
  EXPECT_EQ(ParseIntList("--static-tags", "100,101,7"), (std::vector<int>{100, 101, 7}));
}

TEST(Lists, BadItemsAreNamed) {
  try {
    ParseIntList("--static-tags", "100,1o1");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--static-tags"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("'1o1'"), std::string::npos);
  }
  EXPECT_THROW(ParseNumberList("--tags", ""), ConfigError);
  EXPECT_THROW(ParseNumberList("--tags", "0.1,nan"), ConfigError);
  EXPECT_THROW(ParseIntList("--x", "1.5"), ConfigError);
}

}  // namespace
}  // namespace birdseye::util
