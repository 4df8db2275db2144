# Refits FIT with `CLI fit` into WORK/refit and compares its fit.yaml with the committed WANT.
file(REMOVE_RECURSE ${WORK}/refit)
execute_process(COMMAND ${CLI} fit ${FIT} --out ${WORK}/refit RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "baleka fit failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${WORK}/refit/fit.yaml ${WANT}
  RESULT_VARIABLE diff)
if(diff)
  message(FATAL_ERROR "${WANT} is not what its fit file gives today: refit with "
    "baleka fit ${FIT} and copy its fit.yaml there")
endif()
