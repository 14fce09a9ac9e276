add_library(jetsph_core STATIC
  cell_grid.cpp neighbours.cpp support_pairs.cpp scene.cpp surface.cpp homogenise.cpp solver.cpp time_step.cpp output.cpp run.cpp
  effects/registry.cpp effects/viscosity.cpp effects/surface_tension.cpp kernel_correction.cpp effects/surface_velocity_filter.cpp
  kinds/kind.cpp kinds/registry.cpp kinds/tank.cpp kinds/channel.cpp kinds/drop.cpp kinds/column.cpp kinds/jet.cpp
  kinds/nozzle_inflow.cpp kinds/pinch_off.cpp kinds/collision.cpp
  clusters.cpp liquid_bodies.cpp series_analysis.cpp archive.cpp checkpoint.cpp resume.cpp frames.cpp signals.cpp)
target_include_directories(jetsph_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(jetsph_core PUBLIC JETSPH_VERSION="${PROJECT_VERSION}")
target_compile_options(jetsph_core PRIVATE -Wall -Wextra)
target_link_libraries(jetsph_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus
  fmt::fmt nlohmann_json::nlohmann_json ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})
target_include_directories(jetsph_core PUBLIC ${HDF5_INCLUDE_DIRS})

add_executable(jetsph main.cpp)
target_link_libraries(jetsph PRIVATE jetsph_core CLI11::CLI11)
