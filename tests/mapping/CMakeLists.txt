# tests for mapping: each test_*.cpp is its own executable. gapf_scene: the scale test's world
# generator (scatter_world.hpp, shared with gapf-bench-map) and the rendered sample's truth reader.
gapf_module_tests(mapping gapf::mapping gapf_scene)
