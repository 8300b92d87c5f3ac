# gapf-bench-map: mapping and planning on a generated kilometre world: peak RSS,
# mapping time against detection time for the same frames, planning time.
add_executable(gapf-bench-map main.cpp)
target_link_libraries(gapf-bench-map PRIVATE gapf::mapping gapf::planning gapf::scene CLI11::CLI11 gapf::warnings)
