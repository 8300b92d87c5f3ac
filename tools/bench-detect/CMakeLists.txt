# gapf-bench-detect: per-frame preprocess / forward / postprocess time of gapf::detect.
add_executable(gapf-bench-detect main.cpp)
target_link_libraries(gapf-bench-detect PRIVATE gapf::detect gapf::scene CLI11::CLI11 gapf::warnings)
target_compile_definitions(gapf-bench-detect PRIVATE GAPF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
