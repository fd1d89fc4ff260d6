// birdseye-eval: evaluation tools (see selfloc.h).
#include "eval/selfloc.h"

int main(int argc, char** argv) { return birdseye::eval::RunEval(argc, argv); }
