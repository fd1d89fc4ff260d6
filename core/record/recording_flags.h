#pragma once
// The recording flags every program that writes MCAP segments shares (birdseye-aggregator,
// birdseye-log refuse): --compression, and the retention flags --keep and --max-bytes; the
// aggregator's --record-buffer.
// Header-only over CLI11, which only the tools link.
#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

#include "core/record/mcap.h"

namespace birdseye::record {

// --compression zstd|lz4|none into *compression (default: its current value); any other value
// is a usage error (exit 2).
inline CLI::Option* AddCompressionFlag(CLI::App* app, Compression* compression) {
  // CLI11 reads an enum as its number: the name is checked and replaced by it here.
  const auto by_name = [](std::string& value) -> std::string {
    const auto c = ParseCompression(value);
    if (!c) return "expected zstd, lz4 or none, got \"" + value + "\"";
    value = std::to_string(static_cast<int>(*c));
    return "";
  };
  return app
      ->add_option("--compression", *compression,
                   "MCAP chunk compression: zstd, lz4 or none (default " + FlagName(*compression) + ")")
      ->transform(CLI::Validator(by_name, "zstd|lz4|none"));
}

// --keep N (segments, the open one included; 0: all) and --max-bytes SIZE (closed segments plus
// the open one; a number with an optional unit: 500M = 500e6 bytes, 2GiB = 2^31; 0: no limit).
inline void AddRetentionFlags(CLI::App* app, int* keep, uint64_t* max_bytes) {
  app->add_option("--keep", *keep, "keep at most N segments of this prefix, the open one included (0: all)")
      ->capture_default_str();
  app->add_option("--max-bytes", *max_bytes, "delete the oldest segments beyond SIZE bytes in all (K/M/G = 1000-based, KiB/MiB/GiB; 0: no limit)")
      ->transform(CLI::AsSizeValue(true))
      ->capture_default_str();
}

// --record-buffer SIZE: messages held in memory while the recording cannot be written (a full
// disk), bytes (same units as --max-bytes; 0: none held, all dropped during an outage).
inline void AddRecordBufferFlag(CLI::App* app, uint64_t* buffer_bytes) {
  app->add_option("--record-buffer", *buffer_bytes,
                  "hold up to SIZE bytes of messages in memory while the recording cannot be written, then drop and count "
                  "(K/M/G, KiB/MiB/GiB)")
      ->transform(CLI::AsSizeValue(true))
      ->capture_default_str();
}

}  // namespace birdseye::record
