namespace birdseye::sim { int RunSimTool(int, char**) { return 0; } }
