find_package(benchmark REQUIRED)
add_executable(baleka_bench bench_main.cpp ${PROJECT_SOURCE_DIR}/tests/support/counting_new.cpp)
target_link_libraries(baleka_bench PRIVATE baleka benchmark::benchmark baleka_warnings)
