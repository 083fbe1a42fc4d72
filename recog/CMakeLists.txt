# palletlab::recog — the thesis pipeline: 2-D primitives, calibration, line and circle stereo,
# the wireframe matcher, the can recogniser. Tests live in tests/recog/.
file(GLOB recog_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
palletlab_add_library(recog
  SOURCES ${recog_sources}
  PUBLIC_DEPS palletlab::scenes palletlab::cad palletlab::opencv
  PRIVATE_DEPS TBB::tbb)
