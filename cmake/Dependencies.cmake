# Every third-party dependency of palletlab, found in one place. All of them are Debian 12
# packages, listed in tools/debian-packages.txt, which tools/setup.sh installs.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(embree 3.13 REQUIRED)
find_package(assimp 5.2 REQUIRED)
find_package(TinyGLTF 2.7 REQUIRED)  # header only: see cad/gltf_io.cpp
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
if(PALLETLAB_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(PALLETLAB_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# OpenCV's imported targets carry no include directories on Debian; wrap them in one target.
add_library(palletlab_opencv INTERFACE)
target_include_directories(palletlab_opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(palletlab_opencv INTERFACE ${OpenCV_LIBS})
add_library(palletlab::opencv ALIAS palletlab_opencv)
