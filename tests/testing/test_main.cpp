// main() of every test executable: GoogleTest, with the library log sent to stderr at "warn" so
// test output stays readable (PALLETLAB_TEST_LOG_LEVEL=debug to see more).
#include <gtest/gtest.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdlib>

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  spdlog::set_default_logger(spdlog::stderr_color_mt("test"));
  const char* level = std::getenv("PALLETLAB_TEST_LOG_LEVEL");
  spdlog::set_level(spdlog::level::from_str(level ? level : "warn"));
  return RUN_ALL_TESTS();
}
