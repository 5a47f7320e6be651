#pragma once
// Shared pieces of the bluedart CLI: exit codes, a small argument cursor, error printing.
// Each subcommand lives in its own cmd_*.cpp and is registered in main.cpp.

#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bluedart/core/error.h"

namespace bluedart::cli {

/// Documented exit codes (README, --help).
enum ExitCode : int {
  kExitOk = 0,
  kExitUsage = 1,        ///< bad command line
  kExitBadInput = 2,     ///< the input cannot be read or sampled
  kExitUnavailable = 3,  ///< the remote service cannot be reached or is draining
  kExitCannotWrite = 4,  ///< an output file cannot be written
};

/// Exit code for a core error met while reading or processing input.
int exit_code_for(const core::Error& error);

/// Prints "bluedart: <message>" to stderr, the message made valid UTF-8 (proto::valid_utf8).
void print_error(std::string_view message);

/// Arguments after the subcommand name.
using Args = std::vector<std::string>;

/// Parses a non-negative integer option value; prints an error naming `option` on failure.
std::optional<unsigned long long> parse_count(std::string_view option, std::string_view text);
/// Parses a floating-point option value; prints an error naming `option` on failure.
std::optional<double> parse_number(std::string_view option, std::string_view text);

/// True when stderr is a terminal (progress bars only then).
bool stderr_is_terminal();

/// Draws or clears a one-line progress bar on stderr: "label [#####     ] 42%".
void draw_progress(std::string_view label, double fraction);
void end_progress();

}  // namespace bluedart::cli
