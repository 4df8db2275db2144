# The rig's firmware tree with its circle's set-point tables compiled in: the tree keeps the
# circle's rtraj/thetatraj_lookuptable.h in Inc/circle (2000 points, 10 s a turn) beside the
# square's in Inc, and main.c includes them by name, so Inc/circle comes first. The rest is
# CubeMX's layout, as without a layout file. main.c still counts its table to 4000 points:
# after the first turn it reads past the circle's 2000, so a run stops before the turn's end.
include_dirs:
  - Inc/circle
  - Inc
  - Drivers/STM32F4xx_HAL_Driver/Inc
  - Drivers/CMSIS/Device/ST/STM32F4xx/Include
  - Middlewares/Third_Party/FreeRTOS/Source/include
  - Middlewares/Third_Party/FreeRTOS/Source/CMSIS_RTOS
  - Drivers/CMSIS/Include
