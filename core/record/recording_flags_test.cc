#include "core/record/recording_flags.h"

#include <gtest/gtest.h>

namespace birdseye::record {
namespace {

struct Parsed {
  Compression compression = Compression::kZstd;
  int keep = 0;
  uint64_t max_bytes = 0;
};

// Parses args (after the program name) with the recording flags; throws CLI11's parse errors.
Parsed Parse(std::vector<std::string> args) {
  Parsed p;
  CLI::App app;
  AddCompressionFlag(&app, &p.compression);
  AddRetentionFlags(&app, &p.keep, &p.max_bytes);
  std::reverse(args.begin(), args.end());  // CLI11 takes them last first
  app.parse(args);
  return p;
}

TEST(RecordingFlags, NamesAndSizesParse) {
  const Parsed defaults = Parse({});
  EXPECT_EQ(defaults.compression, Compression::kZstd);
  EXPECT_EQ(defaults.keep, 0);
  EXPECT_EQ(defaults.max_bytes, 0u);
  EXPECT_EQ(Parse({"--compression", "lz4"}).compression, Compression::kLz4);
  EXPECT_EQ(Parse({"--compression", "none"}).compression, Compression::kNone);
  EXPECT_EQ(Parse({"--compression", "zstd"}).compression, Compression::kZstd);
  EXPECT_EQ(Parse({"--keep", "3"}).keep, 3);
  EXPECT_EQ(Parse({"--max-bytes", "123456"}).max_bytes, 123456u);
  EXPECT_EQ(Parse({"--max-bytes", "500M"}).max_bytes, 500'000'000u);
  EXPECT_EQ(Parse({"--max-bytes", "2GiB"}).max_bytes, uint64_t{2} << 30);
}

TEST(RecordingFlags, AnUnknownCompressionIsAParseError) {
  EXPECT_THROW(Parse({"--compression", "gzip"}), CLI::ValidationError);
  EXPECT_THROW(Parse({"--compression", "0"}), CLI::ValidationError);  // names only, not the enum's number
  EXPECT_THROW(Parse({"--max-bytes", "lots"}), CLI::ParseError);
}

}  // namespace
}  // namespace birdseye::record
