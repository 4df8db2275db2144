find_package(benchmark REQUIRED)
add_executable(baleka_bench bench_main.cpp ${PROJECT_SOURCE_DIR}/tests/support/counting_new.cpp)
target_link_libraries(baleka_bench PRIVATE baleka benchmark::benchmark baleka_warnings)

# docs/physics.md: every committed scenario under each physics setting against a fine reference.
add_executable(baleka_physics_table physics_table.cpp)
target_link_libraries(baleka_physics_table PRIVATE baleka baleka_warnings)
if(BALEKA_BUILD_TESTS)
  # The defaults hold their tolerances against the 0.05 ms reference (a physics test: it fails
  # when a default moves the jump's apex, the drop's radius, the spring's frequency, the load
  # cell's gradient or a landing peak past docs/physics.md's tolerances).
  add_test(NAME physics_defaults_against_reference
    COMMAND baleka_physics_table --check --scenarios
      jump_table91,drop_ks500_kd10,drop_ks800_kd0,spring_damper_ks200,spring_damper_joint_ks300,force_calibration,hops_continuous)
  set_tests_properties(physics_defaults_against_reference PROPERTIES TIMEOUT 300)
endif()
if(BALEKA_BUILD_TESTS)
  # ... and the check can fail: at 1 ms the landing radius and the loop error are outside.
  add_test(NAME physics_check_fails_at_1ms
    COMMAND baleka_physics_table --check --scenarios jump_table91,drop_ks800_kd0
      --set physics.timestep_s=0.001)
  set_tests_properties(physics_check_fails_at_1ms PROPERTIES WILL_FAIL TRUE TIMEOUT 300)
endif()

# A Python controller's call per control period, in an embedded /usr/bin/python3.
if(BALEKA_BUILD_PYTHON)
  add_executable(baleka_bench_python bench_python.cpp)
  target_link_libraries(baleka_bench_python PRIVATE baleka_python_bindings pybind11::embed
    benchmark::benchmark baleka_warnings
    -Wl,--whole-archive baleka_examples -Wl,--no-whole-archive)
  set_target_properties(baleka_bench_python PROPERTIES CXX_VISIBILITY_PRESET hidden)
  target_compile_definitions(baleka_bench_python PRIVATE
    BALEKA_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
endif()
