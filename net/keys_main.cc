// birdseye-keys: makes the CURVE key pairs of a site (net/keys.h).
//   birdseye-keys generate --out DIR NAME...   writes DIR/NAME.public and DIR/NAME.secret (0600)
// Existing keys are never overwritten. See docs/security.md for which file goes where.
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "core/util/tool_main.h"
#include "net/keys.h"

int main(int argc, char** argv) {
  using namespace birdseye;
  CLI::App app{"birdseye-keys: CURVE key pairs for the aggregator, nodes, robots and viewers"};
  app.require_subcommand(1);
  std::string log_level = "warn", out;
  std::vector<std::string> names;
  auto* generate = app.add_subcommand("generate", "write OUT/NAME.public and OUT/NAME.secret (mode 0600) for each NAME");
  generate->add_option("--out", out, "folder for the key files (made, mode 0700, if missing)")->required();
  generate->add_option("names", names, "key names: aggregator, a node id (zone3), a robot, a viewer")->required();
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off")->capture_default_str();
  return util::RunTool(app, argc, argv, "birdseye-keys", log_level, [&] {
    for (const auto& name : names) {
      const net::KeyPair pair = net::WriteKeyPair(out, name);
      std::printf("%s/%s.public %s\n%s/%s.secret (secret, mode 0600)\n", out.c_str(), name.c_str(), pair.public_z85.c_str(),
                  out.c_str(), name.c_str());
    }
    return 0;
  });
}
