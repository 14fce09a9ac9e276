# The solver library (jetsph_core) by concept, and the jetsph executable. Includes are rooted at
# the repository: #include "solver/core/state.hpp".
add_library(jetsph_core STATIC
  core/cell_grid.cpp core/neighbours.cpp core/support_pairs.cpp core/surface.cpp core/kernel_correction.cpp
  core/clusters.cpp core/liquid_bodies.cpp core/arrangement.cpp
  incompressibility/density.cpp incompressibility/krylov.cpp incompressibility/constraint_jacobian.cpp
  incompressibility/position_correction.cpp incompressibility/rate_projection.cpp incompressibility/position_method.cpp
  incompressibility/pressure_operators.cpp incompressibility/surface_pressure.cpp incompressibility/surface_velocity.cpp incompressibility/surface_viscous_stress.cpp
  incompressibility/taylor_shift.cpp incompressibility/particle_shifting.cpp incompressibility/pressure_projection.cpp incompressibility/registry.cpp
  solver.cpp time_step.cpp
  effects/registry.cpp effects/viscosity.cpp effects/transposed_viscous_stress.cpp effects/surface_tension.cpp effects/surface_velocity_filter.cpp
  kinds/kind.cpp kinds/registry.cpp kinds/tank.cpp kinds/channel.cpp kinds/drop.cpp kinds/column.cpp
  kinds/collision.cpp kinds/series_analysis.cpp kinds/noise_floor.cpp kinds/jet/jet.cpp kinds/jet/nozzle_inflow.cpp kinds/jet/inflow_noise.cpp kinds/jet/ring_layout.cpp kinds/jet/cross_section_mean.cpp kinds/jet/pinch_off.cpp kinds/jet/column_profile.cpp statistics/sample_statistics.cpp
  io/scene.cpp io/schema_document.cpp io/archive.cpp io/checkpoint.cpp io/resume.cpp io/frames.cpp io/output.cpp
  app/setup.cpp app/check.cpp app/progress.cpp app/failure.cpp app/metrics.cpp app/run.cpp app/signals.cpp)
target_include_directories(jetsph_core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(jetsph_core PUBLIC JETSPH_VERSION="${PROJECT_VERSION}")
target_compile_options(jetsph_core PRIVATE -Wall -Wextra)
target_link_libraries(jetsph_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus
  fmt::fmt nlohmann_json::nlohmann_json ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})
target_include_directories(jetsph_core PUBLIC ${HDF5_INCLUDE_DIRS})

add_executable(jetsph app/main.cpp)
target_link_libraries(jetsph PRIVATE jetsph_core CLI11::CLI11)
