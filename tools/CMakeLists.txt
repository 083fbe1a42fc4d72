# The `palletlab` executable: main.cpp plus one file per subcommand. The subcommands and their
# helpers form a library of their own so that tests/tools/ can test them directly.
file(GLOB tools_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM tools_sources ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(palletlab_tools STATIC ${tools_sources})
target_include_directories(palletlab_tools PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(palletlab_tools PUBLIC palletlab_flags CLI11::CLI11
                                      PRIVATE palletlab::sim palletlab::recog palletlab::scenes
                                              palletlab::cad palletlab::opencv spdlog::spdlog fmt::fmt
                                              nlohmann_json::nlohmann_json TBB::tbb)
target_compile_definitions(palletlab_tools PRIVATE
  PALLETLAB_VERSION="${PROJECT_VERSION}"
  PALLETLAB_ASSIMP_VERSION="${assimp_VERSION}"
  PALLETLAB_TINYGLTF_VERSION="${TinyGLTF_VERSION}")

add_executable(palletlab main.cpp)
target_link_libraries(palletlab PRIVATE palletlab_tools spdlog::spdlog CLI11::CLI11)

# ximgproc (OpenCV contrib) gives `palletlab primitives` its EdgeDrawing peer when installed.
if(TARGET opencv_ximgproc AND EXISTS "${OpenCV_INCLUDE_DIRS}/opencv2/ximgproc/edge_drawing.hpp")
  target_link_libraries(palletlab_tools PRIVATE opencv_ximgproc)
  target_compile_definitions(palletlab_tools PRIVATE PALLETLAB_HAVE_XIMGPROC=1)
else()
  target_compile_definitions(palletlab_tools PRIVATE PALLETLAB_HAVE_XIMGPROC=0)
endif()
