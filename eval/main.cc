// birdseye-eval: robots measured against birdseye's ground truth (see eval_tool.h).
#include "eval/eval_tool.h"

int main(int argc, char** argv) { return birdseye::eval::RunEval(argc, argv); }
