#pragma once
// The entry point every birdseye tool shares: parse the command line, start logging at the
// level asked for, run, and turn whatever escapes into "PROGRAM: error: WHAT" and exit status
// 2. Header-only over CLI11, which only the tools link.
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "core/util/journal.h"
#include "core/util/logging.h"
#include "core/util/version.h"

namespace birdseye::util {

// Parses argv into app, calls InitLogging(log_level) with the level as parsed (bind log_level
// to app's --log-level), runs body() and returns its status. --help prints the help and returns
// 0; --version prints VersionLine(program) ("birdseye-node 0.1.0 (git 8242bbf)") on stdout and
// returns 0. Everything else that goes wrong before or inside body() prints one line
// "PROGRAM: error: WHAT" on stderr (util::PrintError: with "<3>" first when stderr is the
// journal) and returns 2: a parse error ("... (see --help)"), an unknown log level
// ("--log-level: ..."), or an exception escaping body().
template <typename Body>
int RunTool(CLI::App& app, int argc, char** argv, const std::string& program, const std::string& log_level, Body body) {
  app.set_version_flag("--version", VersionLine(program), "print the version and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --help-all, --version
    PrintError(program, std::string(e.what()) + " (see --help)");
    return 2;
  }
  try {
    InitLogging(log_level);
  } catch (const std::exception& e) {
    PrintError(program, std::string("--log-level: ") + e.what());
    return 2;
  }
  try {
    return body();
  } catch (const std::exception& e) {
    PrintError(program, e.what());
  } catch (...) {
    PrintError(program, "unknown exception");
  }
  return 2;
}

}  // namespace birdseye::util
