#include "tools/number_checks.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

namespace palletlab::tools {
namespace {

using ::testing::HasSubstr;

// What a validator says of `input` ("" when it accepts it).
std::string Verdict(const CLI::Validator& check, std::string input) { return check(input); }

TEST(NumberChecks, PositiveAndNonNegativeSayWhatIsWrong) {
  EXPECT_EQ(Verdict(Positive(), "2.5"), "");
  EXPECT_EQ(Verdict(Positive(), "0"), "must be positive, got 0");
  EXPECT_EQ(Verdict(Positive(), "-1e400"), "must be positive, got -1e400");
  EXPECT_EQ(Verdict(NonNegative(), "0"), "");
  EXPECT_EQ(Verdict(NonNegative(), "-0.5"), "must not be negative, got -0.5");
  // Not a number: left to the option's own conversion, which names the option.
  EXPECT_EQ(Verdict(Positive(), "abc"), "");
  EXPECT_EQ(Positive().get_description(), "POSITIVE");
  EXPECT_EQ(NonNegative().get_description(), "NONNEGATIVE");
}

// Parses `args` (after the program name) into a small app with a subcommand; the error, or "".
std::string ParseError(const std::vector<std::string>& args) {
  CLI::App app("test");
  double ratio = 1.0;
  std::uint64_t seed = 1;
  int offset = 0;
  std::vector<double> sizes;
  app.add_option("--ratio", ratio);
  app.add_option("--seed", seed);
  app.add_option("--offset", offset);
  CLI::App* sub = app.add_subcommand("sub");
  sub->add_option("--sizes", sizes);
  GuardNumericOptions(app);
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  return "";
}

TEST(NumberChecks, GuardRefusesNonFiniteFloatsAndNegativeUnsignedValues) {
  EXPECT_EQ(ParseError({"--ratio", "0.25", "--seed", "7", "--offset", "-3"}), "");
  EXPECT_THAT(ParseError({"--ratio", "nan"}), HasSubstr("must be a finite number, got nan"));
  EXPECT_THAT(ParseError({"--ratio", "inf"}), HasSubstr("must be a finite number, got inf"));
  EXPECT_THAT(ParseError({"--ratio", "1e400"}), HasSubstr("must be a finite number"));
  EXPECT_EQ(ParseError({"--ratio", "1e-400"}), "");  // underflows to 0: finite
  EXPECT_THAT(ParseError({"--seed", "-1"}), HasSubstr("must not be negative, got -1"));
  // Subcommands are guarded too, each element of a list.
  EXPECT_EQ(ParseError({"sub", "--sizes", "1", "2"}), "");
  EXPECT_THAT(ParseError({"sub", "--sizes", "1", "nan"}), HasSubstr("must be a finite number"));
}

}  // namespace
}  // namespace palletlab::tools
