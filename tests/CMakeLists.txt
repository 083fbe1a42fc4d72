# GoogleTest suite, mirroring the source folders: tests/<folder>/<unit>_test.cpp becomes the CTest
# test <folder>/<unit>_test. Slow tests get the CTest label `slow` (see PALLETLAB_SLOW_TESTS in
# each folder's CMakeLists.txt); CI runs them all but clang-tidy (label `tidy`, see below).
add_subdirectory(testing)

# palletlab_add_tests_in_folder(<folder> [SLOW unit ...] [DEPS target ...])
function(palletlab_add_tests_in_folder folder)
  cmake_parse_arguments(ARG "" "" "SLOW;DEPS" ${ARGN})
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
  foreach(source ${test_sources})
    get_filename_component(name ${source} NAME_WE)
    string(REGEX REPLACE "_test$" "" unit ${name})
    if(unit IN_LIST ARG_SLOW)
      palletlab_add_test(${folder} ${unit} LABELS slow DEPS ${ARG_DEPS})
    else()
      palletlab_add_test(${folder} ${unit} DEPS ${ARG_DEPS})
    endif()
  endforeach()
endfunction()

add_subdirectory(cad)
add_subdirectory(scenes)
add_subdirectory(sim)
add_subdirectory(recog)
add_subdirectory(tools)

# The tree stays clean under clang-format and clang-tidy (STYLE.md); checked once, on the
# Release build whose compile_commands.json clang-tidy reads.
if(NOT PALLETLAB_SANITIZE)
  add_test(NAME lint/clang_format COMMAND ${PROJECT_SOURCE_DIR}/tools/lint.sh format)
  add_test(NAME lint/clang_tidy COMMAND ${PROJECT_SOURCE_DIR}/tools/lint.sh tidy)
  # clang-tidy over every source took 1582 s on 2 cores before two costly checks were dropped and
  # tests lost performance-* (.clang-tidy, tests/.clang-tidy), 1222 s after (2026-12-14); it grows
  # with the tree (1296 s on 2026-12-25), so `tools/setup.sh test` (CI) leaves the label `tidy`
  # to `tools/setup.sh check`.
  set_tests_properties(lint/clang_tidy PROPERTIES LABELS "slow;tidy" TIMEOUT 2700
                       ENVIRONMENT PALLETLAB_BUILD_DIR=${PROJECT_BINARY_DIR})
endif()
