// SPDX-License-Identifier: MIT
// Subcommand registration. Each command group lives in its own <group>_commands.cc and registers
// its CLI11 subcommands with a callback that does the work and returns the exit code.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <sstream>
#include <string>

#include "bodyfit/core/asset_paths.h"
#include "bodyfit/core/error.h"

namespace bodyfit {

// A bad command line found after parsing (a flag value that contradicts the image or another
// flag): main prints it like any error and exits with kExitUsage.
class UsageError : public Error {
 public:
  explicit UsageError(const std::string& message) : Error(message) {}
};

class UsageErrorBuilder {
 public:
  UsageErrorBuilder() = default;
  UsageErrorBuilder(const UsageErrorBuilder&) = delete;
  UsageErrorBuilder& operator=(const UsageErrorBuilder&) = delete;
  [[noreturn]] ~UsageErrorBuilder() noexcept(false) { throw UsageError(stream_.str()); }
  template <typename T>
  UsageErrorBuilder& operator<<(const T& value) {
    stream_ << value;
    return *this;
  }

 private:
  std::ostringstream stream_;
};

// Exit codes of the bodyfit binary (documented in README "Exit codes").
enum ExitCode : int {
  kExitOk = 0,
  kExitBadInput = 1,   // missing/unreadable/malformed file, bad model or weights
  kExitUsage = 2,      // bad command line
  kExitNothingDone = 3 // input was fine but nothing could be fitted
};

// The command that CLI11 selected; set by the Register* functions' callbacks.
using CommandRunner = std::function<int()>;

// Each registers its subcommands; `assets` (resolved once in main) gives the default files.
void RegisterModelCommands(CLI::App* app, CommandRunner* runner, const AssetPaths& assets);
void RegisterFitCommand(CLI::App* app, CommandRunner* runner, const AssetPaths& assets);
void RegisterPriorCommands(CLI::App* app, CommandRunner* runner, const AssetPaths& assets);
// `bodyfit denoise` (app/denoise_command.cc); registered by RegisterPriorCommands.
void RegisterDenoiseCommand(CLI::App* app, CommandRunner* runner, const AssetPaths& assets);
// `bodyfit view` (app/view.cc).
void RegisterViewCommand(CLI::App* app, CommandRunner* runner, const AssetPaths& assets);

}  // namespace bodyfit

// Like BODYFIT_CHECK, but throws UsageError (exit 2).
#define BODYFIT_USAGE_CHECK(condition) \
  if (condition) {                     \
  } else                               \
    ::bodyfit::UsageErrorBuilder()
