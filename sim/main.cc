// birdseye-sim: simulated zones for tests, calibration practice and the demo.
#include "sim/sim_tool.h"

int main(int argc, char** argv) { return birdseye::sim::RunSimTool(argc, argv); }
