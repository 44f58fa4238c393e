# Residual alarm limits from healthy data (parity_report calibrate); see docs/parity.md.
false_alarm_probability: 1.0e-07
calibration:
  profile: pilot
  seeds:
  - 101
  - 102
  duration_s: 300.0
  date: '2026-12-20'
thresholds:
  primary.u_independent:
    mean: 1.56223
    variance: 3.30774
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
    variance: 2121.19
  secondary.f_u:
    mean: 0.822411
    variance: 3.35939
  secondary.f_yi:
    mean: 0.823348
    variance: 3.35936
  secondary.f_yx:
    mean: 131.716
    variance: 2116.27
  nonlinear.u_independent:
    mean: 0.114663
    variance: 2.2531
  nonlinear.yx_independent:
    mean: 0.085404
    variance: 2.13027
  nonlinear.yi_independent:
    mean: 0.0786191
    variance: 2.2988
  set_of_models.lane1:
    mean: 6.16152
    variance: 18.4817
  set_of_models.lane2:
    mean: 6.30895
    variance: 19.1371
  set_of_models.lane3:
    mean: 6.28338
    variance: 19.5498
  set_of_models.lane4:
    mean: 6.26941
    variance: 19.4665
