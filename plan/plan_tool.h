#pragma once
// birdseye-plan's command line (plan/plan_tool.cc).

namespace birdseye::plan {

// Parses argv into a PlanInput, validates it through PlanInput::Check, logs the effective
// options once at info, prints the plan (Markdown) and with --out writes plan.md, cameras.csv
// and coverage.png. Returns 0, or 2 on bad options or input ("birdseye-plan: error: WHY").
int RunPlan(int argc, char** argv);

}  // namespace birdseye::plan
