# palletlab::cad — part geometry: meshes, the part catalogue, mesh I/O, wireframe models, stable
# poses. Every .cpp in this folder belongs to the library; tests live in tests/cad/.
file(GLOB cad_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
palletlab_add_library(cad
  SOURCES ${cad_sources}
  PUBLIC_DEPS Eigen3::Eigen spdlog::spdlog
  PRIVATE_DEPS assimp::assimp nlohmann_json::nlohmann_json palletlab::opencv)
# tinygltf: only its header is used, compiled once in gltf_io.cpp under a namespace of our own
# (see there why the prebuilt libtinygltf.so must not be linked).
target_include_directories(palletlab_cad SYSTEM PRIVATE $<TARGET_PROPERTY:TinyGLTF::TinyGLTF,INTERFACE_INCLUDE_DIRECTORIES>)
