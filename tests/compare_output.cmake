# Runs `CLI fidelity` and compares its output with the committed DOC byte for byte.
execute_process(COMMAND ${CLI} fidelity OUTPUT_FILE ${WORK}/fidelity.md RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "baleka fidelity failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${WORK}/fidelity.md ${DOC} RESULT_VARIABLE diff)
if(diff)
  message(FATAL_ERROR "docs/fidelity.md is stale: regenerate with baleka fidelity > docs/fidelity.md")
endif()
