gapf_module_tests(world gapf::world)
# The independent checker (tests/support) is shared with the planning tests and measures paths
# of planning::Waypoint.
target_link_libraries(world_test_primitive_world PRIVATE gapf::planning)
