// Checks of the commands' numeric options, with messages that say what is wrong in words.
// CLI11's own PositiveNumber and NonNegativeNumber report "Value 0 not in range 0.000000 to
// 1797…" (a 300-digit bound), and none of its checks rejects NaN, whose comparisons are false.
#pragma once

#include <CLI/CLI.hpp>

namespace palletlab::tools {

// A number > 0 (help: POSITIVE), resp. >= 0 (help: NONNEGATIVE).
const CLI::Validator& Positive();
const CLI::Validator& NonNegative();

// Adds to every option of `app` and of its subcommands, recursively: a finiteness check to the
// floating-point ones (NaN or infinity would stand for "off" or "as the spec says" downstream)
// and a sign check to the unsigned ones (CLI11 wraps -1 to 2^64 - 1). The checks carry no
// description, so --help is unchanged.
void GuardNumericOptions(CLI::App& app);

}  // namespace palletlab::tools
