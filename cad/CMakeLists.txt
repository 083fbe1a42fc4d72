# palletlab::cad — part geometry: meshes, the part catalogue, mesh I/O, wireframe models, stable
# poses. Every .cpp in this folder belongs to the library; tests live in tests/cad/.
file(GLOB cad_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
palletlab_add_library(cad
  SOURCES ${cad_sources}
  PUBLIC_DEPS Eigen3::Eigen spdlog::spdlog
  PRIVATE_DEPS assimp::assimp TinyGLTF::TinyGLTF palletlab::opencv)
