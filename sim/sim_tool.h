#pragma once
namespace birdseye::sim {
// The birdseye-sim command line (subcommands zone, score, sweep). Returns the process exit status.
int RunSimTool(int argc, char** argv);
}  // namespace birdseye::sim
