# palletlab::scenes — cameras and rigs, the scene model and its JSON, the dataset layout, scene
# generators. Every .cpp in this folder belongs to the library; tests live in tests/scenes/.
file(GLOB scenes_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
palletlab_add_library(scenes
  SOURCES ${scenes_sources}
  PUBLIC_DEPS palletlab::cad
  PRIVATE_DEPS nlohmann_json::nlohmann_json palletlab::opencv)
