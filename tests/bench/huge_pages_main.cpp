// main() of the solver benchmarks: they re-execute with huge pages as rdv_plan and rdv_planner do
// (docs/solver.md, "Huge pages"; RDV_HUGE_PAGES=0: without). Without them a solve's fresh arrays
// fault page by page, and how much heap an earlier solve left mapped decides the time (a
// re-solve at k = 1 took 120 ms or 330 ms by the build).
#include <benchmark/benchmark.h>

#include "rdv/common/huge_pages.hpp"

int main(int argc, char** argv) {
  rdv::common::reexec_with_huge_pages(argv);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
