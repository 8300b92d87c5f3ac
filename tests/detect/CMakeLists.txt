# tests for gapf::detect: each test_*.cpp is its own executable (fixtures in tests/data/detect,
# written by tools/detect-fixtures/make_fixtures.py). gapf_scene: the seeded synthetic frames
# (synthetic_frame.hpp) that gapf-bench-detect times on as well.
gapf_module_tests(detect gapf::detect gapf_scene)
