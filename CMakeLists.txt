cmake_minimum_required(VERSION 3.25)
# C is enabled because FindHDF5 needs it even for the C++ API.
project(jetsph VERSION 0.13.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# -ffp-contract=off keeps results identical across compilers that would fuse differently;
# no -ffast-math: bit-identical runs and NaN detection depend on strict IEEE semantics.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG -ffp-contract=off")
# JETSPH_ARCH: the instruction set to compile for, as -march takes it ("native": this machine's;
# empty, the default: the compiler's portable baseline, which runs on any machine of the kind).
set(JETSPH_ARCH "" CACHE STRING "-march value for the solver (empty: portable)")
if(JETSPH_ARCH)
  add_compile_options(-march=${JETSPH_ARCH})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(SQLite3 REQUIRED)
find_package(OpenMP REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

add_subdirectory(solver)
add_subdirectory(runner)
add_subdirectory(benchmarks)

enable_testing()
add_subdirectory(tests)
