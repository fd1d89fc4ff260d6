// birdseye-log: inspect, replay and export recordings (see log_tool.h).
#include "logtool/log_tool.h"

int main(int argc, char** argv) { return birdseye::logtool::RunLogTool(argc, argv); }
