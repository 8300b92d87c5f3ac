# libFuzzer targets, one per reader of user files (tests/fuzz/README.md). Clang only:
# configured with -DGAPF_FUZZ=ON by tools/setup/sanitize.sh, which builds everything with
# -fsanitize=fuzzer-no-link so that the readers are coverage-instrumented.
set(GAPF_FUZZ_TARGETS srt pose_file camera scenario mission path_document movingai onnx class_map camera_poses)
foreach(name ${GAPF_FUZZ_TARGETS})
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE gapf::pipeline gapf::warnings)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
