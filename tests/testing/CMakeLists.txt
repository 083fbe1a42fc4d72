# palletlab_testing: what every test links — GoogleTest/GoogleMock, our main() and the Eigen
# matchers, and all palletlab libraries.
add_library(palletlab_testing STATIC test_main.cpp run_command.cpp)
target_include_directories(palletlab_testing PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(palletlab_testing PUBLIC GTest::gmock GTest::gtest palletlab::sim palletlab::recog
                                               palletlab::scenes palletlab::cad palletlab::opencv
                                               spdlog::spdlog nlohmann_json::nlohmann_json)
target_compile_definitions(palletlab_testing PRIVATE PALLETLAB_EXECUTABLE="$<TARGET_FILE:palletlab>")
