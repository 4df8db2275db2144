find_package(GTest REQUIRED)
include(GoogleTest)

function(baleka_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE baleka GTest::gtest_main baleka_warnings)
  target_compile_definitions(${name} PRIVATE BALEKA_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

baleka_test(test_kinematics)
baleka_test(test_model)
baleka_test(test_crc_frames)
baleka_test(test_drive)
baleka_test(test_bus_firmware)
baleka_test(test_pc_link)
baleka_test(test_sil)
target_compile_definitions(test_sil PRIVATE BALEKA_TEST_SIL_DIR="${CMAKE_CURRENT_SOURCE_DIR}/sil"
  BALEKA_CLI="$<TARGET_FILE:baleka_cli>")
target_compile_definitions(test_pc_link PRIVATE BALEKA_CLI="$<TARGET_FILE:baleka_cli>"
  BALEKA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
baleka_test(test_control)
baleka_test(test_metrics)
baleka_test(test_closed_loop)
target_link_libraries(test_closed_loop PRIVATE -Wl,--whole-archive baleka_examples -Wl,--no-whole-archive)
baleka_test(test_alloc support/counting_new.cpp)
baleka_test(test_render)
baleka_test(test_metric_registry)
baleka_test(test_key_registry)
target_link_libraries(test_key_registry PRIVATE -Wl,--whole-archive baleka_examples -Wl,--no-whole-archive)
baleka_test(test_loader)
target_compile_definitions(test_key_registry PRIVATE BALEKA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_definitions(test_metric_registry PRIVATE BALEKA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_definitions(test_metrics PRIVATE BALEKA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
baleka_test(test_sweep)
baleka_test(test_fit)
target_compile_definitions(test_sweep PRIVATE BALEKA_CLI="$<TARGET_FILE:baleka_cli>")
add_dependencies(test_sweep baleka_cli)
baleka_test(test_cli)
# The example controller library, built in the tree for test_cli (the installed-consumer test
# builds it against the install).
add_library(test_controller_library MODULE
  ${PROJECT_SOURCE_DIR}/examples/controller_library/joint_pd_library.cpp)
target_include_directories(test_controller_library PRIVATE ${PROJECT_SOURCE_DIR}/examples)
target_link_libraries(test_controller_library PRIVATE baleka_control baleka_warnings)
add_dependencies(test_cli test_controller_library)
target_compile_definitions(test_cli PRIVATE
  BALEKA_CONTROLLER_LIBRARY_FILE="$<TARGET_FILE:test_controller_library>"
  BALEKA_SHARED_LIBRARY_FILE="$<TARGET_FILE:baleka>")
baleka_test(test_hostile_input)
target_compile_definitions(test_hostile_input PRIVATE BALEKA_CLI="$<TARGET_FILE:baleka_cli>")
add_dependencies(test_hostile_input baleka_cli)
target_compile_definitions(test_cli PRIVATE BALEKA_CLI="$<TARGET_FILE:baleka_cli>"
  BALEKA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_cli baleka_cli)

# A separate tiny project finds the installed package and links baleka::baleka (not in the
# sanitizer build, whose library needs the sanitizer runtime in every program linking it).
if(NOT BALEKA_SANITIZE)
add_test(NAME install_find_package
  COMMAND ${CMAKE_COMMAND}
    -DSRC=${PROJECT_SOURCE_DIR} -DBIN=${PROJECT_BINARY_DIR}
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install_check
    "-DPYTHON=$<$<BOOL:${BALEKA_BUILD_PYTHON}>:${Python_EXECUTABLE}>"
    -DPYDIR=${BALEKA_PYTHON_INSTALL_DIR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install_check.cmake)
set_tests_properties(install_find_package PROPERTIES TIMEOUT 600)
endif()

# The committed scenarios pass their checks (the regression gate).
file(GLOB BALEKA_SCENARIOS ${PROJECT_SOURCE_DIR}/scenarios/*.yaml ${PROJECT_SOURCE_DIR}/scenarios/faults/*.yaml)
add_test(NAME check_committed_scenarios COMMAND baleka_cli check ${BALEKA_SCENARIOS})
set_tests_properties(check_committed_scenarios PROPERTIES TIMEOUT 600)

# docs/fidelity.md is generated: it must equal what `baleka fidelity` prints today.
add_test(NAME fidelity_doc_is_generated
  COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:baleka_cli> -DDOC=${PROJECT_SOURCE_DIR}/docs/fidelity.md
    -DWORK=${CMAKE_CURRENT_BINARY_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_output.cmake)
set_tests_properties(fidelity_doc_is_generated PROPERTIES TIMEOUT 600)

# The committed calibration is what its fit file gives today: a whole refit (about 4 minutes
# on 2 cores; labelled slow, left out of the sanitizer suite).
add_test(NAME calibration_refits
  COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:baleka_cli>
    -DFIT=${PROJECT_SOURCE_DIR}/calibrations/thesis_rig.fit.yaml
    -DWANT=${PROJECT_SOURCE_DIR}/calibrations/thesis_rig.yaml
    -DWORK=${CMAKE_CURRENT_BINARY_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/refit.cmake)
# Started first (COST): it is the longest, and the rest of the suite runs beside it.
set_tests_properties(calibration_refits PROPERTIES TIMEOUT 1800 LABELS slow COST 10000)

# The fuzz entry points, renamed, replaying their corpora and committed regression inputs.
baleka_test(test_fuzz_regressions ${BALEKA_FUZZ_SOURCES})
target_compile_definitions(test_fuzz_regressions PRIVATE BALEKA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
foreach(src ${BALEKA_FUZZ_SOURCES})
  get_filename_component(t ${src} NAME_WE)
  set_source_files_properties(${src} PROPERTIES COMPILE_DEFINITIONS LLVMFuzzerTestOneInput=${t})
endforeach()

# The sweep as a real Slurm job array (skipped, code 77, where no Slurm cluster is up).
add_test(NAME slurm_job_array_sweep
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh $<TARGET_FILE:baleka_cli>
    ${CMAKE_CURRENT_SOURCE_DIR}/data/sweep_small.yaml ${CMAKE_CURRENT_BINARY_DIR}/slurm_work)
set_tests_properties(slurm_job_array_sweep PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)

# A full disk for real (a small tmpfs; skipped, code 77, where mounting is not allowed).
add_test(NAME disk_full_keeps_results
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/disk_full_test.sh $<TARGET_FILE:baleka_cli>
    ${PROJECT_SOURCE_DIR}/scenarios/jump_table91.yaml ${CMAKE_CURRENT_SOURCE_DIR}/data/sweep_small.yaml
    ${CMAKE_CURRENT_BINARY_DIR}/disk_full_work)
set_tests_properties(disk_full_keeps_results PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# Behaviour unchanged: every committed scenario's outputs against the stored checksums.
add_test(NAME output_checksums
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/output_checksums.sh $<TARGET_FILE:baleka_cli>
    ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/checksums_work)
set_tests_properties(output_checksums PROPERTIES TIMEOUT 600)

# The layers' include directions (and third-party headers only where a layer uses them).
add_test(NAME layer_includes
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DLAYERS=${PROJECT_BINARY_DIR}/layers
    -DCXX=${CMAKE_CXX_COMPILER} -DWORK=${CMAKE_CURRENT_BINARY_DIR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/layer_includes.cmake)

# The Python module's tests (pytest with Debian's /usr/bin/python3), a CTest test per file.
if(BALEKA_BUILD_PYTHON)
  file(GLOB BALEKA_PY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(t ${BALEKA_PY_TESTS})
    get_filename_component(n ${t} NAME_WE)
    add_test(NAME python_${n} COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t})
    set_tests_properties(python_${n} PROPERTIES TIMEOUT 600 LABELS python ENVIRONMENT
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python;BALEKA_CLI=$<TARGET_FILE:baleka_cli>;BALEKA_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()

# The live view in a real window on a virtual display (xvfb-run), labelled `view`.
add_executable(test_view test_view.cpp)
target_link_libraries(test_view PRIVATE baleka GTest::gtest_main baleka_warnings)
target_compile_definitions(test_view PRIVATE BALEKA_CLI="$<TARGET_FILE:baleka_cli>"
  BALEKA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_view baleka_cli)
gtest_discover_tests(test_view DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS view)

# Every system header the build read and every library it links comes from a package that
# scripts/setup.sh installs (or a hard dependency of one): what a fresh machine will have.
add_test(NAME declared_packages
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/declared_packages.py ${PROJECT_BINARY_DIR})
add_test(NAME declared_packages_names_a_missing_package
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/declared_packages_test.sh ${PROJECT_SOURCE_DIR}
    ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/declared_packages_work)

# The repository stands alone, and its documents say what the tool does: every cited path
# exists, every documented `baleka` line still works, every list and count is the tool's.
add_test(NAME repository_stands_alone
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/stands_alone.py ${PROJECT_SOURCE_DIR})
add_test(NAME docs_commands
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs_commands.py $<TARGET_FILE:baleka_cli> ${PROJECT_SOURCE_DIR})
add_test(NAME docs_counts
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs_counts.py $<TARGET_FILE:baleka_cli> ${PROJECT_SOURCE_DIR}
    ${CMAKE_CURRENT_BINARY_DIR}/docs_counts_work)
add_test(NAME docs_checks_can_fail
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs_checks_can_fail.py $<TARGET_FILE:baleka_cli>
    ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/docs_checks_work)
