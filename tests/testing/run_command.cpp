#include "tests/testing/run_command.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace palletlab::testing {
namespace {
std::string Slurp(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}
}  // namespace

CommandOutput RunPalletlab(const std::string& arguments) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("palletlab_cmd_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string command = std::string(PALLETLAB_EXECUTABLE) + " " + arguments + " >" +
                              (dir / "out").string() + " 2>" + (dir / "err").string() +
                              " </dev/null";
  const int status = std::system(command.c_str());
  if (status == -1) throw std::runtime_error("cannot run: " + command);
  CommandOutput output;
  output.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  output.out = Slurp(dir / "out");
  output.err = Slurp(dir / "err");
  std::filesystem::remove_all(dir);
  return output;
}

}  // namespace palletlab::testing
