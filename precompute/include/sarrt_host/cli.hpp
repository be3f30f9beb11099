// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt_host/cli.hpp: conventions shared by the host command-line tools
// (sar-precompute, sar-map, sar-fit, sar-hil, sar-experiment; docs/cli.md):
// --version from the project version (sarrt/version.h), defaults shown in --help, numbers in
// plain decimal only (CLI11 would read 0x10 as 16, 010 as octal 8 and accept
// nan/inf), range validators whose message names the option, terminal-aware
// progress output, "not reached" for censored times, and a printable form of
// untrusted text for messages. Header-only, host only.
#pragma once
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <limits>
#include <string>

#include "sarrt/version.h"  // SARRT_VERSION_STRING (the project version: CTest sarrt_version_matches_project)
#include "sarrt_host/text.hpp"

namespace sarrt_host {

namespace cli_detail {
inline std::string fmt_num(double x) {
  char b[48];
  std::snprintf(b, sizeof b, "%.15g", x);
  return b;
}
}  // namespace cli_detail

/// Validator: plain decimal (see plain_decimal).
inline CLI::Validator decimal_number() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        return plain_decimal(s) ? std::string() : "'" + s + "' is not a plain decimal number";
      },
      "", "DECIMAL");
}

/// Validator: a plain decimal, finite number in [lo, hi] (NaN fails, which
/// CLI::Range lets through; an integer option still refuses a fraction when
/// CLI11 converts it).
inline CLI::Validator within(double lo, double hi) {
  CLI::Validator v(
      [lo, hi](std::string& s) -> std::string {
        if (!plain_decimal(s)) return "'" + s + "' is not a plain decimal number";
        char* end = nullptr;
        const double x = std::strtod(s.c_str(), &end);
        if (end == s.c_str() || *end != '\0' || !std::isfinite(x)) return "'" + s + "' is not a finite number";
        if (x < lo || x > hi)
          return "'" + s + "' is outside [" + cli_detail::fmt_num(lo) + ", " + cli_detail::fmt_num(hi) + "]";
        return std::string();
      },
      "in [" + cli_detail::fmt_num(lo) + ", " + cli_detail::fmt_num(hi) + "]", "WITHIN");
  return v;
}

/// Validator: a finite number in (lo, hi] (an open lower end: "> 0").
inline CLI::Validator above(double lo, double hi = std::numeric_limits<double>::max()) {
  const bool unbounded = hi == std::numeric_limits<double>::max();
  CLI::Validator v(
      [lo, hi, unbounded](std::string& s) -> std::string {
        if (!plain_decimal(s)) return "'" + s + "' is not a plain decimal number";
        char* end = nullptr;
        const double x = std::strtod(s.c_str(), &end);
        if (end == s.c_str() || *end != '\0' || !std::isfinite(x)) return "'" + s + "' is not a finite number";
        if (!(x > lo) || x > hi)
          return "'" + s + "' must be > " + cli_detail::fmt_num(lo) +
                 (unbounded ? std::string() : " and <= " + cli_detail::fmt_num(hi));
        return std::string();
      },
      unbounded ? "> " + cli_detail::fmt_num(lo)
                : "in (" + cli_detail::fmt_num(lo) + ", " + cli_detail::fmt_num(hi) + "]",
      "ABOVE");
  return v;
}

/// The conventions every tool applies: `--version` ("<tool> (sarrt X.Y.Z)"),
/// defaults captured and shown in --help, and every numeric option checked
/// to be plain decimal. Call after adding the options, before parsing.
inline void apply_cli_conventions(CLI::App& app, const std::string& tool) {
  app.set_version_flag("--version", tool + " (sarrt " SARRT_VERSION_STRING ")");
  for (CLI::Option* o : app.get_options()) {
    const std::string t = o->get_type_name();
    const bool numeric = t.rfind("INT", 0) == 0 || t.rfind("UINT", 0) == 0 || t.rfind("FLOAT", 0) == 0 ||
                         t.rfind("NUMBER", 0) == 0;
    if (numeric && o->get_expected_min() > 0) o->check(decimal_number());
  }
}

/// Call before adding options: every later option captures its default for --help.
inline void capture_defaults(CLI::App& app) { app.option_defaults()->always_capture_default(); }

/// True if `f` is a terminal (progress bars with carriage returns only then).
inline bool is_terminal(std::FILE* f) { return ::isatty(::fileno(f)) == 1; }

/// Minutes for humans: "12.3 min", or "not reached" for a negative (censored) time.
inline std::string minutes_or_not_reached(double t_min) {
  if (!(t_min >= 0)) return "not reached";
  char b[48];
  std::snprintf(b, sizeof b, "%.1f min", t_min);
  return b;
}

/// Why `prog` cannot be started, or "" if it can: a name with a '/' must be
/// an executable file, a bare name must be one in $PATH (as execvp looks it
/// up). Lets a tool say "cannot start the node" instead of a later
/// "closed the stream".
inline std::string cannot_execute(const std::string& prog) {
  auto check = [](const std::string& p) -> std::string {
    if (::access(p.c_str(), F_OK) != 0) return "no such file";
    if (::access(p.c_str(), X_OK) != 0) return "not executable";
    return std::string();
  };
  if (prog.empty()) return "empty command";
  if (prog.find('/') != std::string::npos) return check(prog);
  const char* path = std::getenv("PATH");
  std::string dirs = path != nullptr ? path : "/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const std::string dir = end > start ? dirs.substr(start, end - start) : ".";
    if (check(dir + "/" + prog).empty()) return std::string();
    start = end + 1;
  }
  return "not found in PATH";
}

}  // namespace sarrt_host
