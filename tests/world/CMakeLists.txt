gapf_module_tests(world gapf::world)
