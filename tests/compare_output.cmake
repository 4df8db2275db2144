# Runs `CLI fidelity` and compares its output with the committed DOC byte for byte; its chart
# is drawn too, and must be a PNG (its pixels are the renderer's: not compared).
file(REMOVE ${WORK}/fidelity.png)
execute_process(COMMAND ${CLI} fidelity --chart ${WORK}/fidelity.png OUTPUT_FILE ${WORK}/fidelity.md
  RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "baleka fidelity failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${WORK}/fidelity.md ${DOC} RESULT_VARIABLE diff)
if(diff)
  message(FATAL_ERROR "docs/fidelity.md is stale: regenerate with baleka fidelity --chart docs/fidelity.png > docs/fidelity.md")
endif()
file(READ ${WORK}/fidelity.png magic LIMIT 8 HEX)
if(NOT magic STREQUAL "89504e470d0a1a0a")
  message(FATAL_ERROR "baleka fidelity --chart wrote no PNG (${magic})")
endif()
