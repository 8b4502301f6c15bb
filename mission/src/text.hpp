#pragma once

// printf into a std::string: the reports' lines (reporting*.cpp), in printf's formats.

#include <cstdarg>
#include <cstdio>
#include <string>

namespace rdv::mission {

/// What printf(f, ...) would print.
[[gnu::format(printf, 1, 2)]] inline std::string fmt(const char* f, ...) {
  va_list args;
  va_start(args, f);
  va_list again;
  va_copy(again, args);
  const int n = std::vsnprintf(nullptr, 0, f, args);
  va_end(args);
  std::string out(n > 0 ? static_cast<std::size_t>(n) : 0, '\0');
  if (n > 0) std::vsnprintf(out.data(), out.size() + 1, f, again);
  va_end(again);
  return out;
}

}  // namespace rdv::mission
