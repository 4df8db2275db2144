# A controller of one's own, built as a library against an installed baleka:
#   cmake -S examples/controller_library -B build-ctl -DCMAKE_PREFIX_PATH=<baleka's prefix>
#   cmake --build build-ctl
# gives build-ctl/libjoint_pd_library.so, which a scenario runs with
#   controller: {library: build-ctl/libjoint_pd_library.so, params: {r: 0.32}}
cmake_minimum_required(VERSION 3.25)
project(joint_pd_library LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(baleka REQUIRED)
# MODULE: a library to be loaded, not linked. baleka::control is the portable control code a
# controller uses (kinematics, the feedback decoder, the drives' conversions).
add_library(joint_pd_library MODULE joint_pd_library.cpp)
target_include_directories(joint_pd_library PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(joint_pd_library PRIVATE baleka::control)
