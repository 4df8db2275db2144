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
option(BALEKA_BUILD_PYTHON "Build the Python module (pybind11, for /usr/bin/python3)" ON)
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

# --- the layers: a folder each (src/<layer>, include/baleka/<layer>), a target each ---
# Each layer compiles against its own headers and those of the layers it names below it,
# nothing else: its include directory holds only baleka/<layer>, so an include in the wrong
# direction does not compile. (tests/layer_includes.cmake also checks MuJoCo and yaml-cpp,
# whose headers the system include path always has, stay out of the layers below sim.)
#   base      conventions (pi, the drives' signs) and number text (std)
#   control   kinematics, feedback, virtual model, phase machine, controllers (std + Eigen) -> base
#   bus       CRC-16, AMC frames, serial links (std)                 -> base
#   drive     the AMC drives and their protocol endpoints          -> bus
#   firmware  the STM32 firmware's cycle                           -> bus, control
#   sil       a user's firmware built for the host, and its loader  -> base
#   sim       MuJoCo plant, bus system, runner, data paths         -> sil, firmware, drive, ...
#   observe   recorder, metrics, result directories, plots, renders -> sim
#   scenario  key registry, loader, experiments, sweeps            -> observe
function(baleka_layer layer)
  cmake_parse_arguments(L "" "" "SOURCES;DEPS;LIBS" ${ARGN})
  set(stage ${CMAKE_BINARY_DIR}/layers/${layer})
  file(MAKE_DIRECTORY ${stage}/baleka)
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/include/baleka/${layer} ${stage}/baleka/${layer}
    SYMBOLIC)
  add_library(baleka_layer_${layer} OBJECT ${L_SOURCES})
  set_target_properties(baleka_layer_${layer} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_include_directories(baleka_layer_${layer} PUBLIC $<BUILD_INTERFACE:${stage}>)
  foreach(d ${L_DEPS})
    target_link_libraries(baleka_layer_${layer} PUBLIC baleka_layer_${d})
  endforeach()
  target_link_libraries(baleka_layer_${layer} PUBLIC ${L_LIBS} PRIVATE baleka_warnings)
endfunction()

baleka_layer(base SOURCES src/base/number_text.cpp src/base/csv_text.cpp)
baleka_layer(control SOURCES src/control/kinematics.cpp src/control/feedback.cpp
  src/control/virtual_model.cpp src/control/phase_machine.cpp src/control/controller.cpp
  src/control/trajectory.cpp src/control/flashed_controller.cpp src/control/setpoint_fields.cpp
  DEPS base LIBS Eigen3::Eigen)
baleka_layer(bus SOURCES src/bus/crc.cpp src/bus/amc_frame.cpp src/bus/serial_link.cpp DEPS base)
baleka_layer(drive SOURCES src/drive/drive.cpp src/drive/drive_endpoint.cpp DEPS bus base)
baleka_layer(firmware SOURCES src/firmware/firmware.cpp src/firmware/pc_link.cpp DEPS bus control)
baleka_layer(sil SOURCES src/sil/firmware_build.cpp src/sil/firmware_image.cpp DEPS base
  LIBS ${CMAKE_DL_LIBS})
# The firmware library's C ABI, shared with the runtime compiled into each firmware build.
target_include_directories(baleka_layer_sil PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/sil/include)
baleka_layer(sim SOURCES src/sim/plant.cpp src/sim/bus_system.cpp src/sim/runner.cpp
  src/sim/paths.cpp src/sim/version.cpp src/sim/bus_timing.cpp DEPS sil firmware drive bus control LIBS mujoco::mujoco)
target_compile_definitions(baleka_layer_sim PRIVATE
  BALEKA_VERSION="${PROJECT_VERSION}"
  BALEKA_SOURCE_DATA_DIR="${BALEKA_SOURCE_DATA_DIR}"
  BALEKA_INSTALL_DATA_DIR="${BALEKA_INSTALL_DATA_DIR}")
baleka_layer(observe SOURCES src/observe/recorder.cpp src/observe/metrics.cpp
  src/observe/result_dir.cpp src/observe/render.cpp src/observe/plot.cpp
  src/observe/png_writer.cpp DEPS sim LIBS PkgConfig::OSMESA PNG::PNG)
baleka_layer(scenario SOURCES src/scenario/keys.cpp src/scenario/scenario.cpp
  src/scenario/phases.cpp src/scenario/expect.cpp src/scenario/resolve.cpp src/scenario/worker_pool.cpp src/scenario/run_writer.cpp
  src/scenario/sweep.cpp src/scenario/sweep_file.cpp src/scenario/sweep_store.cpp
  src/scenario/sweep_plot.cpp src/scenario/calibration.cpp src/scenario/fit_spec.cpp
  src/scenario/session.cpp src/scenario/compare.cpp src/scenario/controller_library.cpp
  src/scenario/posterior.cpp src/scenario/sil_layout.cpp DEPS observe LIBS yaml-cpp ${CMAKE_DL_LIBS})

pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt_cxx)
baleka_layer(fit SOURCES src/fit/fit.cpp src/fit/predict.cpp DEPS scenario LIBS PkgConfig::NLOPT)

# The live view: a layer of its own above scenario, linked by the tool alone (GLFW, X11).
find_package(glfw3 3.3 REQUIRED)
find_package(X11 REQUIRED)
baleka_layer(view SOURCES src/view/viewer.cpp src/view/window.cpp DEPS scenario
  LIBS glfw X11::X11 mujoco::mujoco)

# The PC link's server and client: above scenario, in the library (POSIX terminals and sockets).
baleka_layer(serve SOURCES src/serve/server.cpp src/serve/port.cpp src/serve/pc_client.cpp
  src/serve/telemetry_log.cpp DEPS scenario)

set(BALEKA_LAYER_INCLUDES)
foreach(layer base control bus drive firmware sil sim observe scenario fit serve)
  list(APPEND BALEKA_LAYER_INCLUDES $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/layers/${layer}>)
endforeach()

# --- baleka::control: the portable part (control, bus, drive, firmware: std + Eigen only) ---
add_library(baleka_control STATIC $<TARGET_OBJECTS:baleka_layer_base>
  $<TARGET_OBJECTS:baleka_layer_control>
  $<TARGET_OBJECTS:baleka_layer_bus> $<TARGET_OBJECTS:baleka_layer_drive>
  $<TARGET_OBJECTS:baleka_layer_firmware>)
add_library(baleka::control ALIAS baleka_control)
set_target_properties(baleka_control PROPERTIES EXPORT_NAME control POSITION_INDEPENDENT_CODE ON)
target_include_directories(baleka_control PUBLIC
  $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/layers/base>
  $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/layers/control>
  $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/layers/bus>
  $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/layers/drive>
  $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/layers/firmware>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(baleka_control PUBLIC Eigen3::Eigen)

# --- baleka::baleka: simulator, observers, scenarios ---
add_library(baleka SHARED $<TARGET_OBJECTS:baleka_layer_sil> $<TARGET_OBJECTS:baleka_layer_sim> $<TARGET_OBJECTS:baleka_layer_observe>
  $<TARGET_OBJECTS:baleka_layer_scenario> $<TARGET_OBJECTS:baleka_layer_fit>
  $<TARGET_OBJECTS:baleka_layer_serve>)
add_library(baleka::baleka ALIAS baleka)
set_target_properties(baleka PROPERTIES EXPORT_NAME baleka POSITION_INDEPENDENT_CODE ON)
target_include_directories(baleka PUBLIC ${BALEKA_LAYER_INCLUDES}
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(baleka
  PUBLIC baleka_control mujoco::mujoco
  PRIVATE yaml-cpp PkgConfig::OSMESA PNG::PNG PkgConfig::NLOPT)

# --- the command-line tool ---
add_executable(baleka_cli src/cli/main.cpp src/cli/args.cpp src/cli/cmd_run.cpp src/cli/cmd_check.cpp
  src/cli/cmd_validate.cpp src/cli/cmd_sweep.cpp src/cli/cmd_fit.cpp src/cli/fidelity.cpp src/cli/fidelity_data.cpp src/cli/cmd_fidelity.cpp
  src/cli/cmd_view.cpp src/cli/cmd_serve.cpp src/cli/cmd_compare.cpp src/cli/cmd_predict.cpp
  src/cli/cmd_sil.cpp src/cli/cmd_log.cpp)
set_target_properties(baleka_cli PROPERTIES OUTPUT_NAME baleka)
target_link_libraries(baleka_cli PRIVATE baleka baleka_layer_view baleka_warnings)

# --- the example second controller, registered by name ---
add_library(baleka_examples STATIC examples/joint_pd_controller.cpp)
target_link_libraries(baleka_examples PUBLIC baleka_control PRIVATE baleka_warnings)
set_target_properties(baleka_examples PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(baleka_cli PRIVATE -Wl,--whole-archive baleka_examples -Wl,--no-whole-archive)

# --- the Python module, for Debian's own interpreter (another python3 on the PATH may lack
# numpy): pin it here, or pass -DPython_EXECUTABLE=... ---
if(BALEKA_BUILD_PYTHON)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development NumPy)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 CONFIG REQUIRED)
  add_subdirectory(python)
endif()

file(GLOB BALEKA_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_*.cpp)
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
# Every layer's headers but the view's: the view is linked into the tool alone, with no
# installed library behind its header.
install(DIRECTORY include/baleka DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  PATTERN view EXCLUDE)
install(DIRECTORY models scenarios calibrations sil DESTINATION ${CMAKE_INSTALL_DATADIR}/baleka)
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

# libFuzzer targets (clang only): cmake -DCMAKE_CXX_COMPILER=clang++ -DBALEKA_FUZZ=ON. One per
# fuzz/fuzz_<name>.cpp; test_fuzz_regressions replays their corpora in the ordinary build.
if(BALEKA_FUZZ)
  foreach(src ${BALEKA_FUZZ_SOURCES})
    get_filename_component(t ${src} NAME_WE)
    add_executable(${t} ${src})
    target_link_options(${t} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(${t} PRIVATE baleka baleka_warnings)
  endforeach()
endif()
