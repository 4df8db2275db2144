find_package(benchmark REQUIRED)
add_executable(baleka_bench bench_main.cpp ${PROJECT_SOURCE_DIR}/tests/support/counting_new.cpp)
target_link_libraries(baleka_bench PRIVATE baleka benchmark::benchmark baleka_warnings)

# docs/physics.md: every committed scenario under each physics setting against a fine reference.
add_executable(baleka_physics_table physics_table.cpp)
target_link_libraries(baleka_physics_table PRIVATE baleka baleka_warnings)
