include(GoogleTest)

# Every test's scratch folders under this build tree (scratch_dir.cpp sets TMPDIR, which
# std::filesystem::temp_directory_path reads), so that two builds, or two clones, never share them.
set(TEST_TMP ${CMAKE_BINARY_DIR}/test-tmp)
file(MAKE_DIRECTORY ${TEST_TMP})
add_library(scratch_dir OBJECT scratch_dir.cpp)
target_compile_definitions(scratch_dir PRIVATE JETSPH_TEST_TMP="${TEST_TMP}")

# Unit tests: seconds. Physics tests: analytic references, a minute or two. CLI: the executable.
add_executable(unit_tests
  unit/test_kernel.cpp unit/test_neighbours.cpp unit/test_viscosity.cpp unit/test_position_correction.cpp
  unit/test_scene.cpp unit/test_surface_tension.cpp unit/test_column.cpp unit/test_jet.cpp
  unit/test_liquid_bodies.cpp unit/test_time_step.cpp unit/test_kernel_correction.cpp
  unit/test_rate_projection.cpp unit/test_pressure_projection.cpp unit/test_noise_floor.cpp unit/test_column_profile.cpp unit/test_sample_statistics.cpp
  unit/test_arrangement.cpp)
target_link_libraries(unit_tests PRIVATE scratch_dir jetsph_core GTest::gtest_main)
gtest_discover_tests(unit_tests PROPERTIES LABELS unit)

add_executable(physics_tests physics/test_tank.cpp physics/test_channel.cpp physics/test_drop.cpp
  physics/test_column.cpp physics/test_jet.cpp)
target_link_libraries(physics_tests PRIVATE scratch_dir jetsph_core GTest::gtest_main)
target_compile_definitions(physics_tests PRIVATE JETSPH_SCENES="${PROJECT_SOURCE_DIR}/studies/scenes")
# The tests that run once per pressure method: the default run holds the position method's (its
# physics tests take 3 minutes) and those of the pressure method (the default) that take seconds; the
# pressure method's others are label "pressure", `ctest -L pressure`, 16 minutes at -j2
# (docs/validation.md has their results).
set(physics_pressure_quick "Method/Tank.*/pressure:Method/Jet.PaperNozzleParticleCounts/pressure:JetPressureMethod.*")
gtest_discover_tests(physics_tests TEST_FILTER "-*/pressure:ColumnPressureMethod.*:DropPressureMethod.*:JetPressureMethod.*" TEST_LIST physics_position
  PROPERTIES LABELS physics TIMEOUT 900)
gtest_discover_tests(physics_tests TEST_FILTER "${physics_pressure_quick}" TEST_LIST physics_pressure_quick
  PROPERTIES LABELS physics TIMEOUT 900)
gtest_discover_tests(physics_tests TEST_FILTER "*/pressure:ColumnPressureMethod.*:DropPressureMethod.*-${physics_pressure_quick}"
  TEST_LIST physics_pressure PROPERTIES LABELS "pressure;physics-pressure" TIMEOUT 900)

add_executable(cli_tests cli/test_cli.cpp cli/test_checkpoint.cpp)
target_link_libraries(cli_tests PRIVATE scratch_dir jetsph_core GTest::gtest_main)
target_compile_definitions(cli_tests PRIVATE JETSPH_BIN="$<TARGET_FILE:jetsph>"
  JETSPH_SCENES="${PROJECT_SOURCE_DIR}/studies/scenes")
add_dependencies(cli_tests jetsph)
gtest_discover_tests(cli_tests PROPERTIES LABELS cli TIMEOUT 600)
# docs/scenes.md is what `jetsph schema --markdown` prints, to the byte.
add_test(NAME Docs.ScenesMarkdownIsGeneratedFromTheSchema
  COMMAND sh -c "\"$1\" schema --markdown | diff -u \"$2\" - || { echo \"$2 differs from the schema: regenerate it with jetsph schema --markdown > docs/scenes.md\"; exit 1; }"
          sh $<TARGET_FILE:jetsph> ${PROJECT_SOURCE_DIR}/docs/scenes.md)
set_tests_properties(Docs.ScenesMarkdownIsGeneratedFromTheSchema PROPERTIES LABELS cli)

# Finer resolutions (label "convergence"): excluded from the default run, `ctest -L convergence`.
add_executable(convergence_tests physics/test_convergence.cpp)
target_link_libraries(convergence_tests PRIVATE scratch_dir jetsph_core GTest::gtest_main)
target_compile_definitions(convergence_tests PRIVATE JETSPH_SCENES="${PROJECT_SOURCE_DIR}/studies/scenes")
gtest_discover_tests(convergence_tests PROPERTIES LABELS convergence TIMEOUT 1800)

# Coarse jets of issue 4 (label "jet"): minutes each, excluded from the default run, `ctest -L jet`.
add_executable(jet_tests physics/test_jet_long.cpp)
target_link_libraries(jet_tests PRIVATE scratch_dir jetsph_core GTest::gtest_main)
target_compile_definitions(jet_tests PRIVATE JETSPH_SCENES="${PROJECT_SOURCE_DIR}/studies/scenes")
gtest_discover_tests(jet_tests PROPERTIES LABELS jet TIMEOUT 3600)

# The runner (label "runner", in the default run): study expansion, and jetsweep end to end.
add_executable(runner_tests runner/test_study.cpp runner/test_jetsweep.cpp runner/test_report.cpp
  runner/test_case_rules.cpp runner/test_statistics.cpp runner/test_upgrade.cpp)
target_link_libraries(runner_tests PRIVATE scratch_dir jetsweep_core GTest::gtest_main SQLite::SQLite3)
target_compile_definitions(runner_tests PRIVATE JETSWEEP_BIN="$<TARGET_FILE:jetsweep>" JETSPH_BIN="$<TARGET_FILE:jetsph>"
  JETSPH_SCENES="${PROJECT_SOURCE_DIR}/studies/scenes" JETSPH_STUDIES="${PROJECT_SOURCE_DIR}/studies"
  JETSPH_SOURCE="${PROJECT_SOURCE_DIR}")
add_dependencies(runner_tests jetsweep jetsph)
gtest_discover_tests(runner_tests PROPERTIES LABELS runner TIMEOUT 600)

# Long runner checks: the chaos test (label "chaos") and the statistical test of determinism
# (label "statistics"); minutes each, excluded from the default run: `ctest -L 'chaos|statistics'`.
add_executable(chaos_tests runner/test_chaos.cpp)
target_link_libraries(chaos_tests PRIVATE scratch_dir GTest::gtest_main SQLite::SQLite3 nlohmann_json::nlohmann_json)
target_compile_definitions(chaos_tests PRIVATE JETSWEEP_BIN="$<TARGET_FILE:jetsweep>"
  JETSPH_SCENES="${PROJECT_SOURCE_DIR}/studies/scenes")
target_include_directories(chaos_tests PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(chaos_tests jetsweep jetsph)
gtest_discover_tests(chaos_tests PROPERTIES LABELS chaos TIMEOUT 1800)

add_executable(statistics_tests physics/test_determinism_statistics.cpp)
target_link_libraries(statistics_tests PRIVATE scratch_dir jetsph_core GTest::gtest_main)
target_compile_definitions(statistics_tests PRIVATE JETSPH_SCENES="${PROJECT_SOURCE_DIR}/studies/scenes")
gtest_discover_tests(statistics_tests PROPERTIES LABELS statistics TIMEOUT 1800)

# Stability suite (label "stability", in the default run): hard cases at coarse resolutions.
add_executable(stability_tests stability/test_stability.cpp)
target_link_libraries(stability_tests PRIVATE scratch_dir jetsph_core GTest::gtest_main)
target_compile_definitions(stability_tests PRIVATE JETSPH_SCENES="${PROJECT_SOURCE_DIR}/studies/scenes")
gtest_discover_tests(stability_tests TEST_FILTER "-*/pressure:ColumnPressureMethod.*" TEST_LIST stability_position
  PROPERTIES LABELS stability TIMEOUT 900)
set(stability_pressure_quick "Method/Stability.TooLargeACflIsRefused/pressure:Method/Stability.SatelliteDropletsOfOneAndSevenParticles/pressure:Method/Stability.TwoDropsCollidingHeadOn/pressure:Method/Stability.AForcedDivergenceStopsWithADiagnosticAndKeepsTheCheckpoint/pressure")
gtest_discover_tests(stability_tests TEST_FILTER "${stability_pressure_quick}" TEST_LIST stability_pressure_quick
  PROPERTIES LABELS stability TIMEOUT 900)
gtest_discover_tests(stability_tests TEST_FILTER "*/pressure-${stability_pressure_quick}" TEST_LIST stability_pressure
  PROPERTIES LABELS "pressure;stability-pressure" TIMEOUT 900)

# jetsweep on a real single-node SLURM (label "slurm", in the default run): the fixture starts
# slurmctld, slurmd and munge on localhost (tests/slurm/start-slurm.sh, root; it installs the
# Debian packages when they are missing) and stops them afterwards.
set(SLURM_CI_ROOT /tmp/jetsph-slurm-ci)
add_test(NAME slurm_start COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/start-slurm.sh)
add_test(NAME slurm_stop COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/stop-slurm.sh)
# It skips (77) where it cannot run, not as root; the SLURM tests then skip too, saying why.
set_tests_properties(slurm_start PROPERTIES FIXTURES_SETUP slurm LABELS slurm TIMEOUT 600 SKIP_RETURN_CODE 77
  ENVIRONMENT "SLURM_CI_ROOT=${SLURM_CI_ROOT};SLURM_CI_PORT=6917")
set_tests_properties(slurm_stop PROPERTIES FIXTURES_CLEANUP slurm LABELS slurm
  ENVIRONMENT "SLURM_CI_ROOT=${SLURM_CI_ROOT}")
add_executable(slurm_tests slurm/test_slurm.cpp)
target_link_libraries(slurm_tests PRIVATE scratch_dir GTest::gtest_main SQLite::SQLite3 nlohmann_json::nlohmann_json)
target_include_directories(slurm_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(slurm_tests PRIVATE JETSWEEP_BIN="$<TARGET_FILE:jetsweep>"
  JETSPH_SCENES="${PROJECT_SOURCE_DIR}/studies/scenes")
add_dependencies(slurm_tests jetsweep jetsph)
gtest_discover_tests(slurm_tests PROPERTIES LABELS slurm TIMEOUT 600 FIXTURES_REQUIRED slurm RUN_SERIAL TRUE
  ENVIRONMENT "SLURM_CONF=${SLURM_CI_ROOT}/etc/slurm.conf"
  SKIP_REGULAR_EXPRESSION "no SLURM test cluster")
