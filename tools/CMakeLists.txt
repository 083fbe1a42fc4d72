# The `palletlab` executable: main.cpp plus one file per subcommand.
file(GLOB tools_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(palletlab ${tools_sources})
target_link_libraries(palletlab PRIVATE palletlab::sim palletlab::recog palletlab::scenes
                                        palletlab::cad palletlab::opencv CLI11::CLI11
                                        spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json TBB::tbb)
target_compile_definitions(palletlab PRIVATE
  PALLETLAB_VERSION="${PROJECT_VERSION}"
  PALLETLAB_ASSIMP_VERSION="${assimp_VERSION}"
  PALLETLAB_TINYGLTF_VERSION="${TinyGLTF_VERSION}")
