#pragma once
// birdseye-eval's command line: selfloc, lanes, static, robustness (eval/eval_tool.cc).

namespace birdseye::eval {

// Parses argv, validates every option through its Options::Check, logs the effective options
// once at info and runs one subcommand. Returns the exit status: 0, 1 (static: no position had
// a sample), 2 on bad options or input ("birdseye-eval: error: WHY" on stderr).
int RunEval(int argc, char** argv);

}  // namespace birdseye::eval
