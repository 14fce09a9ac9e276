add_library(jetsweep_core STATIC study.cpp database.cpp process.cpp case_store.cpp scheduler.cpp report.cpp
  slurm.cpp cluster.cpp exec.cpp)
target_include_directories(jetsweep_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(jetsweep_core PRIVATE -Wall -Wextra)
target_link_libraries(jetsweep_core PUBLIC jetsph_core SQLite::SQLite3)

add_executable(jetsweep main.cpp)
target_link_libraries(jetsweep PRIVATE jetsweep_core CLI11::CLI11)
target_compile_definitions(jetsweep PRIVATE JETSPH_DEFAULT_BIN="$<TARGET_FILE:jetsph>"
  JETSPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(jetsweep jetsph)
