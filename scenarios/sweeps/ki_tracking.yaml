name: ki_tracking
description: >
  Table 9.2: circle tracking on the firmware law over the integral gain (both axes), the
  Pearson correlation of the foot's x with its target.
base: ../circle_ki200.yaml
axes:
  - key: [controller.phases.0.radial.ki, controller.phases.0.tangential.ki]
    values: [5, 10, 200, 500, 800]
metrics: [rho_x, rho_y, rms_tracking_error_m, saturated_cycles]
plot: {metric: rho_x, x: controller.phases.0.radial.ki+controller.phases.0.tangential.ki}
