// Runs the real `palletlab` executable from a test, capturing exit status, stdout and stderr.
#pragma once

#include <string>

namespace palletlab::testing {

struct CommandOutput {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// Runs `palletlab <arguments>` through the shell; `arguments` is pasted verbatim.
CommandOutput RunPalletlab(const std::string& arguments);

}  // namespace palletlab::testing
