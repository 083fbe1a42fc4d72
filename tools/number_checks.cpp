#include "tools/number_checks.h"

#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>

namespace palletlab::tools {
namespace {

// The number `input` spells (±infinity beyond the range of double, as strtod says), or nothing
// when it is not one: the option's own conversion then says so.
std::optional<double> ParseNumber(const std::string& input) {
  char* end = nullptr;
  const double value = std::strtod(input.c_str(), &end);
  if (end == input.c_str()) return std::nullopt;
  return value;
}

}  // namespace

const CLI::Validator& Positive() {
  static const CLI::Validator check(
      [](std::string& input) -> std::string {
        const std::optional<double> value = ParseNumber(input);
        return !value || *value > 0.0 ? "" : "must be positive, got " + input;
      },
      "POSITIVE");
  return check;
}

const CLI::Validator& NonNegative() {
  static const CLI::Validator check(
      [](std::string& input) -> std::string {
        const std::optional<double> value = ParseNumber(input);
        return !value || *value >= 0.0 ? "" : "must not be negative, got " + input;
      },
      "NONNEGATIVE");
  return check;
}

void GuardNumericOptions(CLI::App& app) {
  const CLI::Validator finite(
      [](std::string& input) -> std::string {
        const std::optional<double> value = ParseNumber(input);
        return !value || std::isfinite(*value) ? "" : "must be a finite number, got " + input;
      },
      "");
  const CLI::Validator not_negative(
      [](std::string& input) -> std::string {
        return input.find('-') == std::string::npos ? "" : "must not be negative, got " + input;
      },
      "");
  for (CLI::Option* option : app.get_options()) {
    const std::string type = option->get_type_name();
    if (type.starts_with("FLOAT")) option->check(finite);
    if (type.starts_with("UINT")) option->check(not_negative);
  }
  for (CLI::App* sub : app.get_subcommands({})) GuardNumericOptions(*sub);
}

}  // namespace palletlab::tools
