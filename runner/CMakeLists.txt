# The runner library: store/ (studies, the database, case folders), local/ (processes, the
# scheduler on this machine's cores), slurm/ (job arrays, reconciliation, array tasks); and jetsweep.
add_library(jetsweep_core STATIC store/study.cpp store/database.cpp store/schema.cpp store/staleness.cpp store/case_store.cpp store/extension.cpp
  local/process.cpp local/case_exit.cpp local/scheduler.cpp slurm/slurm.cpp slurm/task_ref.cpp slurm/exec_record.cpp
  slurm/cluster.cpp slurm/exec.cpp report.cpp)
target_include_directories(jetsweep_core PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
# runner/build_commit.hpp in the build tree: the commit of the sources, refreshed at every build.
add_custom_target(build_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${PROJECT_BINARY_DIR}/runner/build_commit.hpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/build_commit.cmake
  BYPRODUCTS ${PROJECT_BINARY_DIR}/runner/build_commit.hpp)
add_dependencies(jetsweep_core build_commit)
target_compile_options(jetsweep_core PRIVATE -Wall -Wextra)
target_link_libraries(jetsweep_core PUBLIC jetsph_core SQLite::SQLite3)

add_executable(jetsweep main.cpp)
target_link_libraries(jetsweep PRIVATE jetsweep_core CLI11::CLI11)
target_compile_definitions(jetsweep PRIVATE JETSPH_DEFAULT_BIN="$<TARGET_FILE:jetsph>"
  JETSPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(jetsweep jetsph)
