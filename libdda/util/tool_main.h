#pragma once
// Shared life cycle of every executable: --help/--version from CLI11, one-line errors,
// exit codes 0 = ok, 1 = bad input, 2 = usage, 3 = internal error.
#include <CLI/CLI.hpp>
#include <exception>
#include <functional>
#include <iostream>
#include <new>
#include <string>

#include "util/atomic_file.h"
#include "util/error.h"

namespace dda {

enum ExitCode { kExitOk = 0, kExitBadInput = 1, kExitUsage = 2, kExitInternal = 3 };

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
    std::cerr << app.get_name() << ": usage error: " << e.what() << " (see --help)\n";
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
