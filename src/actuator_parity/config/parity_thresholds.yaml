# Residual alarm limits from healthy data (parity_report calibrate); see docs/parity.md.
false_alarm_probability: 1.0e-07
calibration:
  profile: pilot
  seeds:
  - 101
  - 102
  duration_s: 60.0
  date: '2026-12-13'
thresholds:
  primary.u_independent:
    mean: 1.4849
    variance: 2.81573
  primary.yx_independent:
    mean: 0.0343576
    variance: 2.18141
  primary.yi_independent:
    mean: 0.153206
    variance: 2.31676
  secondary.f_R:
    mean: 0.233639
    variance: 3.86636
  secondary.f_d:
    mean: 120.416
    variance: 2148.83
  secondary.f_u:
    mean: 0.756415
    variance: 3.4747
  secondary.f_yi:
    mean: 0.758369
    variance: 3.47477
  secondary.f_yx:
    mean: 120.002
    variance: 2144.24
  nonlinear.u_independent:
    mean: 0.111997
    variance: 2.23584
  nonlinear.yx_independent:
    mean: 0.0824192
    variance: 2.16885
  nonlinear.yi_independent:
    mean: 0.0774405
    variance: 2.29991
  set_of_models.lane1:
    mean: 6.43846
    variance: 16.4412
  set_of_models.lane2:
    mean: 6.62226
    variance: 19.3603
  set_of_models.lane3:
    mean: 6.63486
    variance: 17.082
  set_of_models.lane4:
    mean: 6.94837
    variance: 17.1352
