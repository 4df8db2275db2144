name: bomb
duration_s: 0.1
events:
  - &a0 {t_s: 0.0, type: trigger}
  - &a1 [*a1, *a0, *a0, *a0, *a0, *a0, *a0, *a0, *a0]
  - &a2 [*a1, *a1, *a1, *a1, *a1, *a1, *a1, *a1, *a1]
  - &a3 [*a2, *a2, *a2, *a2, *a2, *a2, *a2, *a2, *a2]
QQQQQ  - &a4 [*a3, *a3, *a3, *a3, *a3, *a3, *a3, *a3, *a3]
  - &a5 [*a4, *a4, *a4, *a4, *a4, *a4, *a4, *a4, *a4]
  - &a6 [*a5, *a5, *a5, *a5, *a5, *a5, *a5, *a5, *a5]
  - &a7 [*a6, *a6, *a6, *a6, *a6, *a6, *a6, *a6, *a6]
