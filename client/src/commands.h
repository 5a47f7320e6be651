#pragma once
// The subcommands of the bluedart CLI, one per cmd_*.cpp.

#include "cli.h"

namespace bluedart::cli {

/// `bluedart sample INPUT -n N -o OUT [...]` (cmd_sample.cpp).
int run_sample(const Args& args);
/// `bluedart shapes`: lists the built-in shapes (cmd_sample.cpp).
int run_shapes(const Args& args);

}  // namespace bluedart::cli
