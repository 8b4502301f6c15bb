#pragma once

// Command-line checks every rdv program shares (rdv_plan and the DDS processes): finite ranges
// for real-valued options and the one exit code of a bad command line. Header-only: include it
// only from a program's command-line code, which links CLI11 (rdv_common itself does not).
//
// Why not CLI::Range / CLI::NonNegativeNumber: they compare with < and >, so NaN passes both
// tests ("--time-scale nan" was accepted), and ±inf passes a one-sided bound.

#include <charconv>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include "rdv/common/disturbance.hpp"
#include "rdv/common/error.hpp"
#include "rdv/common/identifier.hpp"
#include "rdv/common/risk_bound.hpp"

namespace rdv::common {

/// The exit code of every bad command line (README): CLI11's own codes (104-114) are not used.
inline constexpr int kExitUsage = 2;

/// Parses a double the way CLI11 does, but rejects what is not finite. Returns false and sets
/// `why` when the text is not a finite number.
inline bool parse_finite(const std::string& text, double& value, std::string& why) {
  double v = 0.0;
  if (!CLI::detail::lexical_cast(text, v)) {
    why = "\"" + text + "\" is not a number";
    return false;
  }
  if (!std::isfinite(v)) {
    why = "must be a finite number, got " + text;
    return false;
  }
  value = v;
  return true;
}

inline std::string format_bound(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

/// A finite value in [lo, hi]; with `zero_allowed`, also exactly 0 (an "off" value below lo).
/// `unit` is appended to the bounds in the message, e.g. " s".
inline CLI::Validator finite_range(double lo, double hi, const std::string& unit = "", bool zero_allowed = false) {
  std::string desc = (zero_allowed ? "0 or " : "") + std::string("in [") + format_bound(lo) + ", " + format_bound(hi) +
                     "]" + unit;
  return CLI::Validator(
      [lo, hi, unit, zero_allowed, desc](std::string& text) -> std::string {
        double v = 0.0;
        std::string why;
        if (!parse_finite(text, v, why)) return why;
        if (zero_allowed && v == 0.0) return {};
        if (!(v >= lo && v <= hi)) return "must be " + desc + ", got " + text;
        return {};
      },
      "FINITE " + desc);
}

/// A risk bound δ (rdv/common/risk_bound.hpp): a finite value in [0, 1], for every --delta.
inline CLI::Validator risk_bound() { return finite_range(kRiskBoundMin, kRiskBoundMax); }

/// An integer in [lo, hi], written in decimal digits with an optional leading '-': no '+', no
/// hex or octal prefix, no spaces, and a value beyond 64 bits is out of range, not saturated
/// (so that "-1" or "18446744073709551616" never wraps or clamps into an unsigned option).
inline CLI::Validator count_range(long long lo, long long hi) {
  const std::string desc = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, desc](std::string& text) -> std::string {
        const std::size_t digits_from = !text.empty() && text[0] == '-' ? 1 : 0;
        const bool decimal = text.size() > digits_from &&
                             text.find_first_not_of("0123456789", digits_from) == std::string::npos;
        if (!decimal) return "must be " + desc + " in decimal digits, got \"" + text + "\"";
        long long v = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (ec != std::errc() || end != text.data() + text.size() || v < lo || v > hi)
          return "must be " + desc + ", got " + text;
        return {};
      },
      desc);
}

/// A team or vehicle id (common::identifier_problem: the rule, in identifier.hpp).
inline CLI::Validator identifier() {
  return CLI::Validator([](std::string& text) -> std::string { return identifier_problem(text); }, "ID");
}

namespace detail {
/// Why the folder `dir` cannot take new files ("" when it can): it must exist, be a folder and
/// be writable, and no part of `path` may be longer than the file system allows.
inline std::string unwritable_folder(const std::filesystem::path& dir, const std::filesystem::path& path) {
  for (const auto& part : path)
    if (part.native().size() > 255) return "a part of the path is longer than 255 bytes";
  std::error_code ec;
  const auto st = std::filesystem::status(dir, ec);
  if (ec || !std::filesystem::exists(st)) return "folder " + dir.string() + " does not exist";
  if (!std::filesystem::is_directory(st)) return dir.string() + " is not a folder";
  // Whether a file can be made there, found by making one (permissions, a read-only mount and
  // file systems such as /proc all answer this one way).
  const auto probe = dir / (".rdv_write_probe." + std::to_string(::getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) return "folder " + dir.string() + " does not take new files (" + std::strerror(errno) + ")";
  ::close(fd);
  ::unlink(probe.c_str());
  return {};
}
inline std::filesystem::path folder_of(const std::filesystem::path& p) {
  return p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
}
}  // namespace detail

/// An output file or file prefix (PREFIX.csv, PREFIX.png): its folder exists and is writable,
/// checked before anything runs, so a long solve never ends in a file it cannot write.
inline CLI::Validator output_file() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const std::filesystem::path p(text);
        if (text.empty() || p.filename().empty()) return "expected a file name, got \"" + text + "\"";
        const std::string why = detail::unwritable_folder(detail::folder_of(p), p);
        return why.empty() ? why : "cannot write " + text + ": " + why;
      },
      "FILE");
}

/// An output folder: a writable folder, or one that can be made (its parent is a writable folder).
inline CLI::Validator output_folder() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const std::filesystem::path p(text);
        if (text.empty()) return "expected a folder";
        std::error_code ec;
        const bool exists = std::filesystem::exists(p, ec);
        const std::string why =
            exists ? detail::unwritable_folder(p, p) : detail::unwritable_folder(detail::folder_of(p.lexically_normal()), p);
        return why.empty() ? why : "cannot write into " + text + ": " + why;
      },
      "DIR");
}

/// One --disturbance spec (rdv/common/disturbance.hpp): a bad one is a bad command line,
/// with the parser's message naming the field.
inline CLI::Validator disturbance_spec() {
  return CLI::Validator(
      [](std::string& spec) -> std::string {
        try {
          Disturbances d;
          add_disturbance(d, spec);
        } catch (const Error& e) {
          return e.what();
        }
        return {};
      },
      "SPEC");
}

/// The help text of --disturbance, the same in every program.
inline constexpr const char* kDisturbanceHelp =
    "Change the simulated world, not the model (repeatable): ugv_stop:T:N (the UGV stands still N s from sim time "
    "T), ugv_speed:F (the UGV patrols at F x its speed, 0 < F <= 1), extra_task:K:X:Y (the UAV flies through (X, Y) "
    "on its way into tour node K+1), new_task:K:X:Y (the same, announced to the planner at tour node K, which replans "
    "with it), uav_energy_bias:F (every leg needs F x the modelled energy); docs/simulation.md";

/// Adds --disturbance SPEC (repeatable) to `app`, parsed into `out` during parsing: a bad spec,
/// or two that do not go together (ugv_speed twice, two extra tasks at one tour node), is a bad
/// command line (kExitUsage) with the parser's message.
inline CLI::Option* add_disturbance_option(CLI::App& app, Disturbances& out) {
  return app
      .add_option_function<std::vector<std::string>>(
          "--disturbance",
          [&out](const std::vector<std::string>& specs) {
            try {
              out = parse_disturbances(specs);
            } catch (const Error& e) {
              throw CLI::ValidationError("--disturbance", e.what());
            }
          },
          kDisturbanceHelp)
      ->check(disturbance_spec());
}

/// Prints CLI11's message (or the help) and returns the exit code: 0 for --help, else kExitUsage.
inline int usage_exit(const CLI::App& app, const CLI::ParseError& e) {
  const int cli11 = app.exit(e);
  return cli11 == 0 ? 0 : kExitUsage;
}

}  // namespace rdv::common
