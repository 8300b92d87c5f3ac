# Tests mirror the modules. Each test_*.cpp in a module folder becomes its own executable
# (so one broken file does not take the others down), linked with that folder's libraries.
# Tests log at error level (tests/support/test_main.cpp).
set(GAPF_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)

add_library(gapf_test_main STATIC support/test_main.cpp)
target_link_libraries(gapf_test_main PUBLIC GTest::gtest gapf::world)
target_include_directories(gapf_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(gapf_test_main PUBLIC
  GAPF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GAPF_TEST_DATA_DIR="${GAPF_TEST_DATA_DIR}"
  GAPF_BINARY_DIR="${PROJECT_BINARY_DIR}")

# Test executables labelled "slow": the accuracy runs of the bundled model and the paper worlds'
# 100-seed statistics; the end-to-end runs that render or detect dozens of frames (real-scale
# samples, noisy sample, SRT dialects, 30 fps keyframe flight, photo and DEM surveys): under ASan each takes
# minutes, and the normal suite covers them; the sanitizer stage (tools/setup/sanitize.sh) runs
# every unit test of the code they call, and does not build them (GAPF_BUILD_SLOW_TESTS=OFF).
set(GAPF_SLOW_TESTS quality_test_detector_map detect_test_bundled_model mapping_test_sample_geometry
                    planning_test_paper_worlds pipeline_test_real_scale_sample pipeline_test_real_scale_benchmark
                    pipeline_test_uncertainty_sample pipeline_test_run_srt_dialects pipeline_test_keyframes
                    pipeline_test_photo_survey pipeline_test_survey_truth pipeline_test_dem_survey)
option(GAPF_BUILD_SLOW_TESTS "Build the test executables labelled slow (GAPF_SLOW_TESTS)" ON)
# Labelled "benchmark" instead: the full 500 m real-scale line (about 400 s of CPU). The README's
# test command and CI run `ctest -LE benchmark` and cover it with the 200 m line of
# pipeline_test_real_scale_sample; `ctest -L benchmark` runs it; the sanitizer stage leaves out both
# labels.
set(GAPF_BENCHMARK_TESTS pipeline_test_real_scale_benchmark)
# ctest -j starts the costliest tests first, from Testing/Temporary/CTestCostData.txt once the
# suite has run; on a fresh clone there is none, so the long end-to-end runs declare a cost (about
# their longest test's wall seconds at -j2 in that file) and do not start last and hold the suite
# up on one core.
set(GAPF_TEST_COSTS pipeline_test_real_scale_sample=120 pipeline_test_keyframes=35 pipeline_test_run_srt_dialects=20
                    pipeline_test_photo_survey=16 pipeline_test_viewer_chromium=13 pipeline_test_uncertainty_sample=9
                    pipeline_test_run=9)

# gapf_module_tests(<prefix> <libraries...>), called from tests/<module>/CMakeLists.txt: every
# test_*.cpp of that folder becomes the executable <prefix>_test_<name>.
function(gapf_module_tests folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
  foreach(src ${sources})
    get_filename_component(name ${src} NAME_WE)
    set(target ${folder}_${name})
    if(NOT GAPF_BUILD_SLOW_TESTS AND target IN_LIST GAPF_SLOW_TESTS)
      continue()
    endif()
    add_executable(${target} ${src})
    target_link_libraries(${target} PRIVATE gapf_test_main ${ARGN} gapf::warnings)
    set_property(GLOBAL APPEND PROPERTY GAPF_TEST_TARGETS ${target})
    # One label each (gtest_discover_tests does not pass a list through): benchmark or slow.
    set(properties)
    if(target IN_LIST GAPF_BENCHMARK_TESTS)
      list(APPEND properties LABELS benchmark)
    elseif(target IN_LIST GAPF_SLOW_TESTS)
      list(APPEND properties LABELS slow)
    endif()
    foreach(entry ${GAPF_TEST_COSTS})
      if(entry MATCHES "^${target}=(.+)$")
        list(APPEND properties COST ${CMAKE_MATCH_1})
      endif()
    endforeach()
    if(properties)
      set(properties PROPERTIES ${properties})
    endif()
    gtest_discover_tests(${target} TEST_PREFIX "${folder}." DISCOVERY_TIMEOUT 60
                         WORKING_DIRECTORY ${PROJECT_BINARY_DIR} ${properties})
  endforeach()
endfunction()

add_subdirectory(world)
add_subdirectory(planning)
add_subdirectory(detect)
add_subdirectory(mapping)
add_subdirectory(pipeline)
add_subdirectory(quality)
add_subdirectory(cluster)
add_subdirectory(bench)

# libFuzzer targets (clang; tools/setup/sanitize.sh turns them on).
option(GAPF_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only)" OFF)
if(GAPF_FUZZ)
  add_subdirectory(fuzz)
endif()

# gapf_suite: what ctest runs and the fuzz targets, without the tools that no test starts
# (gapf-microbench, scene_bench, gapf-bench-detect, gapf-eval-detect, gapf-bench-map; gapf-render
# unless the slow tests are built). The sanitizer stage builds it instead of all: the normal build
# compiles every tool.
get_property(GAPF_TEST_TARGETS GLOBAL PROPERTY GAPF_TEST_TARGETS)
add_custom_target(gapf_suite)
add_dependencies(gapf_suite gapf ${GAPF_TEST_TARGETS})
foreach(t scene_tests gapf-bench)
  if(TARGET ${t})
    add_dependencies(gapf_suite ${t})
  endif()
endforeach()
if(GAPF_BUILD_SLOW_TESTS)
  add_dependencies(gapf_suite gapf-render)  # the slow end-to-end tests and cluster.slurm_array_job render
endif()
if(GAPF_FUZZ)
  get_property(fuzz_targets DIRECTORY fuzz PROPERTY BUILDSYSTEM_TARGETS)
  add_dependencies(gapf_suite ${fuzz_targets})
endif()
