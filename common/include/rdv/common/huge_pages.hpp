#pragma once

// Transparent huge pages for the solver's large arrays (docs/solver.md, "Huge pages").

namespace rdv::common {

/// Re-executes the running program (/proc/self/exe, same arguments, same process id) once with
/// GLIBC_TUNABLES=glibc.malloc.hugetlb=1 added, so that glibc's malloc advises the kernel to
/// back its large blocks by transparent huge pages (glibc >= 2.35, THP in `madvise` mode).
/// glibc reads the tunable only at start-up, hence the re-execution. Returns without doing
/// anything when GLIBC_TUNABLES already names the tunable (also after the re-execution) or when
/// RDV_HUGE_PAGES=0; returns with the environment unchanged when the exec fails.
void reexec_with_huge_pages(char** argv);

}  // namespace rdv::common
