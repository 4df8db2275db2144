name: ev
duration_s: 0.5
events:
  - {t_s: 0.1, type: set, key: controller.phases.*.tangential.scale, value: 0.1}
  - {t_s: 0.2, type: set, key: stance.r_cmd, value: 0.3}
  - {t_s: 0.3, type: trigger}
