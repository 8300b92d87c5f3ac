# gapf-bench-detect: per-frame preprocess / forward / postprocess time of gapf::detect.
add_executable(gapf-bench-detect main.cpp peer.cpp)
target_link_libraries(gapf-bench-detect PRIVATE gapf::detect gapf::scene CLI11::CLI11 nlohmann_json::nlohmann_json gapf::warnings)
target_compile_definitions(gapf-bench-detect PRIVATE GAPF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# gapf-eval-detect: accuracy of detector variants (mAP@0.5, small-object recall, identical outputs).
add_executable(gapf-eval-detect eval.cpp)
target_link_libraries(gapf-eval-detect PRIVATE gapf::detect gapf::scene CLI11::CLI11 gapf::warnings)
target_compile_definitions(gapf-eval-detect PRIVATE GAPF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
