# tools/bench: the paper's Tables 4/5 for the seven planners and OMPL's planners through the same
# World interface (gapf-bench), and Google Benchmark microbenchmarks of the hot kernels
# (gapf-microbench). README.md documents the commands; RESULTS.md holds a full run.
if(NOT GAPF_BUILD_BENCHMARKS)
  return()
endif()
find_package(ompl REQUIRED)
find_package(benchmark REQUIRED)
# omplConfig.cmake lists Boost's unversioned .so files, which only the Boost -dev packages ship;
# libompl.so already records its own Boost dependencies, and we call no Boost code ourselves.
list(FILTER OMPL_LIBRARIES EXCLUDE REGEX "boost|^ode$")

add_library(gapf_bench_core STATIC
  src/random_world.cpp
  src/voxel_grid.cpp
  src/voxel_maze.cpp
  src/halls.cpp
  src/ompl_planners.cpp
  src/trials.cpp
  src/report.cpp)
target_include_directories(gapf_bench_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
# The tests' independent brute-force checker is the bench's collision oracle too.
target_include_directories(gapf_bench_core PUBLIC ${PROJECT_SOURCE_DIR}/tests/support)
target_include_directories(gapf_bench_core SYSTEM PUBLIC ${OMPL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(gapf_bench_core PUBLIC gapf::planning ${OMPL_LIBRARIES} ${OpenCV_LIBS} PRIVATE gapf::warnings)

add_executable(gapf-bench src/main.cpp)
target_link_libraries(gapf-bench PRIVATE gapf_bench_core CLI11::CLI11 gapf::warnings)
target_compile_definitions(gapf-bench PRIVATE GAPF_BENCH_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/data/scenarios")

add_executable(gapf-microbench src/microbench.cpp)
target_link_libraries(gapf-microbench PRIVATE gapf_bench_core benchmark::benchmark gapf::warnings)
target_compile_definitions(gapf-microbench PRIVATE GAPF_BENCH_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/data/scenarios")

# CI smoke test: every planner runs on every scenario and every returned path passes the
# independent check (gapf-bench exits non-zero otherwise).
if(GAPF_BUILD_TESTS)
  add_test(NAME bench.smoke
           COMMAND gapf-bench --quick --out ${CMAKE_CURRENT_BINARY_DIR}/smoke --scenario-dir ${PROJECT_SOURCE_DIR}/data/scenarios
                   --movingai ${PROJECT_SOURCE_DIR}/tests/data/movingai/small.3dscen
           WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  set_tests_properties(bench.smoke PROPERTIES TIMEOUT 120)
endif()
