# Residual alarm limits from healthy data (parity_report calibrate); see docs/parity.md.
false_alarm_probability: 1.0e-07
calibration:
  profile: pilot
  seeds:
  - 101
  - 102
  duration_s: 300.0
  date: '2026-12-13'
thresholds:
  primary.u_independent:
    mean: 1.56223
    variance: 3.28226
  primary.yx_independent:
    mean: 0.0340489
    variance: 2.1331
  primary.yi_independent:
    mean: 0.160539
    variance: 2.28759
  secondary.f_R:
    mean: 0.228307
    variance: 3.69303
  secondary.f_d:
    mean: 131.794
    variance: 2120.97
  secondary.f_u:
    mean: 0.8228
    variance: 3.35939
  secondary.f_yi:
    mean: 0.823439
    variance: 3.35936
  secondary.f_yx:
    mean: 131.716
    variance: 2115.87
  nonlinear.u_independent:
    mean: 0.114697
    variance: 2.2531
  nonlinear.yx_independent:
    mean: 0.0853939
    variance: 2.13027
  nonlinear.yi_independent:
    mean: 0.0783331
    variance: 2.2988
  set_of_models.lane1:
    mean: 6.18652
    variance: 19.1607
  set_of_models.lane2:
    mean: 6.34865
    variance: 19.0975
  set_of_models.lane3:
    mean: 6.04075
    variance: 19.4796
  set_of_models.lane4:
    mean: 6.24175
    variance: 18.8589
