# palletlab::sim — everything that knows the truth: the Embree scene, path tracer, sensor model,
# ground truth, dataset generation and scoring. Tests live in tests/sim/.
file(GLOB sim_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
palletlab_add_library(sim
  SOURCES ${sim_sources}
  PUBLIC_DEPS palletlab::scenes palletlab::cad
  PRIVATE_DEPS embree TBB::tbb palletlab::opencv)
