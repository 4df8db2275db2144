cmake_minimum_required(VERSION 3.25)
project(baleka VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BALEKA_BUILD_TESTS "Build the GoogleTest suite" ON)
option(BALEKA_BUILD_BENCH "Build the Google Benchmark targets" ON)
option(BALEKA_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BALEKA_FUZZ "Build the libFuzzer targets (needs clang; implies the sanitizers)" OFF)
if(BALEKA_SANITIZE OR BALEKA_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(BALEKA_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

include(GNUInstallDirs)
# Relative: an install to any prefix finds its own libbaleka.so.
file(RELATIVE_PATH BALEKA_BIN_TO_LIB "${CMAKE_INSTALL_FULL_BINDIR}" "${CMAKE_INSTALL_FULL_LIBDIR}")
set(CMAKE_INSTALL_RPATH "$ORIGIN/${BALEKA_BIN_TO_LIB}")
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(mujoco REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(PNG REQUIRED)

# Warnings as errors on project code only.
add_library(baleka_warnings INTERFACE)
target_compile_options(baleka_warnings INTERFACE -Wall -Wextra -Wshadow -Wpedantic -Werror)

# Data directory (models/, scenarios/) the tool falls back to when run from anywhere.
set(BALEKA_SOURCE_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
set(BALEKA_INSTALL_DATA_DIR "${CMAKE_INSTALL_FULL_DATADIR}/baleka")

# --- control: the portable part (standard library + Eigen fixed-size only) ---
add_library(baleka_control STATIC
  src/kinematics.cpp
  src/feedback.cpp
  src/crc.cpp
  src/amc_frame.cpp
  src/drive.cpp
  src/drive_endpoint.cpp
  src/serial_link.cpp
  src/firmware.cpp
  src/bus_system.cpp
  src/virtual_model.cpp
  src/phase_machine.cpp
  src/controller.cpp
  src/trajectory.cpp
)
add_library(baleka::control ALIAS baleka_control)
set_target_properties(baleka_control PROPERTIES EXPORT_NAME control POSITION_INDEPENDENT_CODE ON)
target_include_directories(baleka_control PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(baleka_control PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:baleka_warnings>)

# --- baleka: simulator, scenarios, outputs ---
add_library(baleka SHARED
  src/plant.cpp
  src/runner.cpp
  src/recorder.cpp
  src/metrics.cpp
  src/scenario.cpp
  src/scenario_keys.cpp
  src/scenario_phases.cpp
  src/scenario_expect.cpp
  src/experiment.cpp
  src/sweep.cpp
  src/render.cpp
  src/plot.cpp
  src/png_writer.cpp
  src/paths.cpp
  src/result_dir.cpp
  src/version.cpp
)
add_library(baleka::baleka ALIAS baleka)
set_target_properties(baleka PROPERTIES EXPORT_NAME baleka POSITION_INDEPENDENT_CODE ON)
target_include_directories(baleka PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(baleka
  PUBLIC baleka_control mujoco::mujoco
  PRIVATE yaml-cpp PkgConfig::OSMESA PNG::PNG $<BUILD_INTERFACE:baleka_warnings>)
target_compile_definitions(baleka PRIVATE
  BALEKA_VERSION="${PROJECT_VERSION}"
  BALEKA_SOURCE_DATA_DIR="${BALEKA_SOURCE_DATA_DIR}"
  BALEKA_INSTALL_DATA_DIR="${BALEKA_INSTALL_DATA_DIR}")

# --- the command-line tool ---
add_executable(baleka_cli src/cli/main.cpp src/cli/fidelity.cpp)
set_target_properties(baleka_cli PROPERTIES OUTPUT_NAME baleka)
target_link_libraries(baleka_cli PRIVATE baleka baleka_warnings)

# --- the example second controller, registered by name ---
add_library(baleka_examples STATIC examples/joint_pd_controller.cpp)
target_link_libraries(baleka_examples PUBLIC baleka_control PRIVATE baleka_warnings)
target_link_libraries(baleka_cli PRIVATE -Wl,--whole-archive baleka_examples -Wl,--no-whole-archive)

if(BALEKA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BALEKA_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# --- install and package config ---
install(TARGETS baleka baleka_control EXPORT balekaTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS baleka_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/baleka DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY models scenarios DESTINATION ${CMAKE_INSTALL_DATADIR}/baleka)
install(EXPORT balekaTargets NAMESPACE baleka:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/baleka)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/balekaConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/balekaConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/baleka)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/balekaConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/balekaConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/balekaConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/baleka)

# libFuzzer targets (clang only): cmake -DCMAKE_CXX_COMPILER=clang++ -DBALEKA_FUZZ=ON
if(BALEKA_FUZZ)
  foreach(t fuzz_amc_decoder fuzz_firmware_parser fuzz_scenario_loader)
    add_executable(${t} fuzz/${t}.cpp)
    target_link_options(${t} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(${t} PRIVATE baleka baleka_warnings)
  endforeach()
endif()
