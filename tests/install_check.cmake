# Installs the build tree into a scratch prefix, then configures, builds and runs a consumer
# project that uses find_package(baleka) and links baleka::baleka.
file(REMOVE_RECURSE ${WORK})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BIN} --prefix ${WORK}/prefix
  RESULT_VARIABLE rc OUTPUT_QUIET)
if(rc)
  message(FATAL_ERROR "install failed: ${rc}")
endif()
foreach(f include/baleka/control/kinematics.hpp include/baleka/scenario/keys.hpp
    share/baleka/models/baleka.xml bin/baleka
    lib/cmake/baleka/balekaConfig.cmake)
  if(NOT EXISTS ${WORK}/prefix/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
# A header is installed only with a library behind it: the view is the tool's alone.
if(EXISTS ${WORK}/prefix/include/baleka/view)
  message(FATAL_ERROR "include/baleka/view is installed, without a library that has the view")
endif()
# The installed tool runs from its prefix (a relative RPATH finds the installed library).
execute_process(COMMAND ${WORK}/prefix/bin/baleka --version RESULT_VARIABLE rc
  OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc OR NOT out MATCHES "^baleka ")
  message(FATAL_ERROR "the installed bin/baleka does not run: ${rc} ${out} ${err}")
endif()
execute_process(COMMAND ${WORK}/prefix/bin/baleka validate
  ${WORK}/prefix/share/baleka/scenarios/jump_table91.yaml RESULT_VARIABLE rc
  OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc)
  message(FATAL_ERROR "the installed bin/baleka cannot validate its own scenario: ${out} ${err}")
endif()
# The installed Python package imports from its site directory (a relative RPATH finds the
# installed library) and runs an installed scenario.
if(PYTHON)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${WORK}/prefix/${PYDIR}
    ${PYTHON} -c "import baleka, sys; r = baleka.run(sys.argv[1]); print(baleka.__file__, r.metrics['apex_height_m'])"
    ${WORK}/prefix/share/baleka/scenarios/jump_table91.yaml
    WORKING_DIRECTORY ${WORK} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc OR NOT out MATCHES "^${WORK}/prefix/${PYDIR}/baleka/__init__.py 0.4")
    message(FATAL_ERROR "the installed Python package does not run: ${rc} ${out} ${err}")
  endif()
  message(STATUS "python: ${out}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SRC}/tests/consumer -B ${WORK}/consumer
  -DCMAKE_PREFIX_PATH=${WORK}/prefix RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "consumer configure failed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK}/consumer RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "consumer build failed")
endif()
execute_process(COMMAND ${WORK}/consumer/consumer ${WORK}/prefix/share/baleka/models/baleka.xml
  RESULT_VARIABLE rc OUTPUT_VARIABLE out)
message(STATUS "${out}")
if(rc)
  message(FATAL_ERROR "consumer run failed")
endif()
# A controller of one's own, built as a library against the installed package (the
# documented example, examples/controller_library), and run by the installed tool from a
# scenario's controller.library: the leg is held where the library's controller holds it.
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SRC}/examples/controller_library
  -B ${WORK}/controller_library -DCMAKE_PREFIX_PATH=${WORK}/prefix RESULT_VARIABLE rc
  OUTPUT_QUIET)
if(rc)
  message(FATAL_ERROR "examples/controller_library does not configure against the install")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK}/controller_library RESULT_VARIABLE rc
  OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc)
  message(FATAL_ERROR "examples/controller_library does not build: ${out} ${err}")
endif()
set(lib ${WORK}/controller_library/libjoint_pd_library.so)
execute_process(COMMAND ${WORK}/prefix/bin/baleka run ${SRC}/examples/joint_pd.yaml
  --set controller.library=${lib} --out ${WORK}/library_run
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc)
  message(FATAL_ERROR "the installed tool does not run the library's controller: ${out} ${err}")
endif()
# Released from r = 0.28 m, held at 0.32 m: the leg never folds below where it started.
execute_process(COMMAND ${WORK}/prefix/bin/baleka check ${SRC}/examples/joint_pd.yaml
  --set controller.library=${lib} --set expect.min_leg_radius_m.min=0.27
  --set expect.min_leg_radius_m.max=0.29
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc)
  message(FATAL_ERROR "the library's controller does not hold the leg: ${out} ${err}")
endif()
file(READ ${WORK}/library_run/scenario.resolved.yaml resolved)
if(NOT resolved MATCHES "library: ${WORK}/controller_library/libjoint_pd_library.so")
  message(FATAL_ERROR "the resolved scenario does not record the library: ${resolved}")
endif()
message(STATUS "controller library: ${out}")
