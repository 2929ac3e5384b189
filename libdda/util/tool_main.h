#pragma once
// Shared life cycle of every executable: --help/--version from CLI11, one-line errors,
// exit codes 0 = ok, 1 = bad input, 2 = usage, 3 = internal error.
#include <CLI/CLI.hpp>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include "util/atomic_file.h"
#include "util/error.h"

namespace dda {

enum ExitCode { kExitOk = 0, kExitBadInput = 1, kExitUsage = 2, kExitInternal = 3 };

/// A number > 0 (CLI::PositiveNumber writes DBL_MAX out in full as its upper bound).
inline CLI::Validator positive_number() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(s, v) || !std::isfinite(v)) return "expected a number, got '" + s + "'";
        return v > 0 ? std::string() : "must be > 0, got " + s;
      },
      "NUMBER > 0");
}

/// A number in the closed range [lo, hi], both bounds written as %g.
inline CLI::Validator number_in_range(double lo, double hi) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%g, %g]", lo, hi);
  const std::string range = buf;
  return CLI::Validator(
      [lo, hi, range](std::string& s) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(s, v) || !std::isfinite(v)) return "expected a number, got '" + s + "'";
        return v >= lo && v <= hi ? std::string() : "must be in " + range + ", got " + s;
      },
      "NUMBER in " + range);
}

/// Arguments CLI11 could not place: an unknown option is named as unknown, a stray word as
/// unexpected. CLI11 checks required options before extras, so without this `tool --bogus x y`
/// would say "--output is required".
inline std::string unplaced_arguments(const std::vector<std::string>& extra) {
  std::string msg;
  for (const std::string& a : extra) {
    if (!msg.empty()) msg += "; ";
    if (a.size() > 1 && a[0] == '-' && !(std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.'))
      msg += "unknown option '" + a.substr(0, a.find('=')) + "'";
    else
      msg += "unexpected argument '" + a + "'";
  }
  return msg;
}

/// Parses with `app`, then runs `body`. Every error becomes "<tool>: error: <message>" on stderr.
inline int run_tool(CLI::App& app, int argc, char** argv, const std::function<void()>& body) {
  app.set_version_flag("--version", std::string(app.get_name()) + " (landslide-dda) " DDA_VERSION);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    const std::vector<std::string> extra = app.remaining();
    std::cerr << app.get_name() << ": usage error: " << (extra.empty() ? std::string(e.what()) : unplaced_arguments(extra))
              << " (see --help)\n";
    return kExitUsage;
  }
  install_temporary_cleanup();  // SIGINT/SIGTERM remove half-written outputs
  try {
    body();
  } catch (const InternalError& e) {
    std::cerr << app.get_name() << ": internal error: " << e.what() << "\n";
    return kExitInternal;
  } catch (const InputError& e) {
    std::cerr << app.get_name() << ": error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::bad_alloc&) {
    std::cerr << app.get_name() << ": error: out of memory (an input too large for this machine?)\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << app.get_name() << ": error: " << e.what() << "\n";
    return kExitBadInput;
  }
  return kExitOk;
}

}  // namespace dda
