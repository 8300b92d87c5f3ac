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
# 100-seed statistics. The sanitizer stage
# (tools/setup/sanitize.sh) leaves them out with ctest -LE slow; the normal suite runs them.
# Also the end-to-end runs that render or detect dozens of frames (real-scale sample, noisy
# sample, SRT dialects, 30 fps keyframe flight): under ASan each takes minutes, and the normal
# suite covers them; the sanitizer stage runs every unit test of the code they call.
set(GAPF_SLOW_TESTS quality_test_detector_map detect_test_bundled_model mapping_test_sample_geometry
                    planning_test_paper_worlds pipeline_test_real_scale_sample pipeline_test_uncertainty_sample
                    pipeline_test_run_srt_dialects pipeline_test_keyframes
                    pipeline_test_photo_survey pipeline_test_survey_truth)

# gapf_module_tests(<prefix> <libraries...>), called from tests/<module>/CMakeLists.txt: every
# test_*.cpp of that folder becomes the executable <prefix>_test_<name>.
function(gapf_module_tests folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
  foreach(src ${sources})
    get_filename_component(name ${src} NAME_WE)
    set(target ${folder}_${name})
    add_executable(${target} ${src})
    target_link_libraries(${target} PRIVATE gapf_test_main ${ARGN} gapf::warnings)
    set(labels)
    if(target IN_LIST GAPF_SLOW_TESTS)
      set(labels PROPERTIES LABELS slow)
    endif()
    gtest_discover_tests(${target} TEST_PREFIX "${folder}." DISCOVERY_TIMEOUT 60
                         WORKING_DIRECTORY ${PROJECT_BINARY_DIR} ${labels})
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
