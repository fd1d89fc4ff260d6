// birdseye-plan: where to hang cameras, what it costs, how well it will see (see planner.h).
#include "plan/plan_tool.h"

int main(int argc, char** argv) { return birdseye::plan::RunPlan(argc, argv); }
