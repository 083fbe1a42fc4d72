# palletlab::sim — everything that knows the truth: the Embree scene, path tracer, sensor model,
# ground truth, dataset generation and scoring. Tests live in tests/sim/.
file(GLOB sim_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
palletlab_add_library(sim
  SOURCES ${sim_sources}
  PUBLIC_DEPS palletlab::scenes palletlab::cad
  PRIVATE_DEPS embree TBB::tbb palletlab::opencv)
# The path tracer's inner loop takes square roots on every ray: without errno (which nothing here
# reads) std::sqrt is one instruction instead of an instruction plus a range check and call.
# The results are bit-identical.
# GeneratorVersion (sim/generator_version.h) names the project's version.
target_compile_definitions(palletlab_sim PRIVATE PALLETLAB_VERSION="${PROJECT_VERSION}")
target_compile_options(palletlab_sim PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno>)
