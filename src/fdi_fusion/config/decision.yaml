# Every number of the decisions (fdi_fusion): the symptoms' bands and tests, confirmation and
# release times, isolation delays, warm-ups. The one source of these values: fusion_node reads
# this file (or the file of its parameter decision_file, over this one) and so does the offline
# pipeline (fdi_analyze, fdi_evaluate: through the nodes' parameters, fdi_fusion.settings), so
# live and offline decide with the same numbers. A user's file may give any subset of the names
# below; an unknown name, a value of the wrong type or outside its range is refused with the
# reason (fdi_fusion.decision_config holds the ranges and units). Times are seconds of sample time.

evidence:  # fdi_fusion.evidence.EvidenceOptions: from estimate and residual frames to symptoms
  # false-alarm probability per evaluation of an EKF parameter test (50 Hz estimate frames): the
  # estimate outside its band by more than z(P_fa) of its sd (docs/fusion.md)
  parameter_false_alarm: 1.0e-6
  # per evaluation of the NIS tests (the 500-update window mean, the median of the last frames)
  nis_false_alarm: 1.0e-6
  # estimate frames (0.18 s at 50 Hz) of the fast innovation test, a median: odd. The 500-update
  # window keeps a transient for seconds; the median of 9 frames tells within 0.2 s whether the
  # filter explains the data now, robust to the isolated spikes of friction reversals
  nis_fast_frames: 9
  nis_fast_release: 0.2  # s: the fast NIS test is released as fast as it confirms
  ekf_confirm: 0.2  # s an EKF test must hold before its symptom is confirmed (10 estimate frames)
  # cylinder filters: a leak or wear is a slow plant fault, while a fast ram step (a demand jump)
  # throws the leakage estimate up for a few tenths of a second with a small sd
  cylinder_confirm: 1.0
  parity_confirm: 0.005  # s: 5 residual frames (the parity node tests each statistic at P_fa 1e-7 per sample)
  release: 1.0  # s without the raw test before a confirmed symptom is released
  # the EKF's support of a parameter (its information from the data, 0..1) below which its
  # estimate is no evidence (a parameter the excitation does not reach)
  min_support: 0.5
  # healthy bands, relative to nominal unless stated. Coil heating of +40 K is +16 % R and a coil
  # 40 K colder -16 %: no fault; a margin beyond both
  coil_low: 0.75  # x R0: below the coldest healthy coil (-16 %)
  coil_high: 1.3  # x R0: above the hottest healthy coil (+16 %)
  # an open coil: the EKF cannot estimate R beyond some 3-4 R0 (no current, R unobservable), so
  # above 2.5 R0 (40 % of the current left) a coil is reported open
  coil_break: 2.5
  sensor_bias_band: 0.05  # V: 0.5 % of the LVDT's +-10 V, 10 sd of its 5 mV noise
  sensor_hard_band: 3.0  # V: a stuck LVDT (0 V or +-10 V) is far beyond any bias
  sensor_scale_band: 0.03  # relative: 3 % of the scale factor
  # x F_C0: the healthy estimate stays within 10 % (tests/actuator_ekf/test_accuracy.py), the
  # friction faults of the suites are x3
  friction_high: 1.6
  # x D_vis0: the healthy D_vis estimate is 15-20 % high and weakly identified (docs/ekf.md)
  damping_high: 2.0
  leakage_high: 3.0  # x K_Li0: the healthy estimate moves within a factor 3 (tests/actuator_ekf/test_accuracy.py)
  # x y0, the mean overlap of the supported edges: their healthy estimates are within 10 % (2 um,
  # tests/actuator_ekf/test_accuracy.py)
  overlap_low: 0.5
  # the parity node's line fit of each LVDT against the median of the others (hardware redundancy)
  fit_confirm: 0.1  # s
  fit_min_spread: 0.2  # V: the others' median must move this much (std over the fit's 0.2 s)
  stuck_slope: 0.2  # a lane whose slope is below this no longer follows the spool (stuck sensor)
  fit_max_residual: 0.03  # V rms: a worse fit (a step inside the fit's memory) is no evidence
  # V: lane j's LVDT off the median of the others. The parity node filters that offset over
  # 0.1 s: with 5 mV of LVDT noise its sd is about 0.5 mV, so 10 mV is 20 sd. A spool sensor
  # fault the parity space locates by its lane pattern but the hardware redundancy does not see
  # is no sensor fault (seen live: a coil-1 voltage fault with lanes 1, 3 and 4 alarming was
  # decided as spool_sensor2 with a 1 mV offset)
  spool_offset_min: 0.01
  # the coil current shares (parity node: coil j's current as a share of the other coils'
  # median, which one voltage drives) name an open coil: its current within coil_open_current of
  # 0 while the others carry coil_share_min_current or more, entered from a healthy share
  # within coil_open_transition or held while the others' current moved by coil_open_spread.
  # A: with 15 mA in the others, a healthy coil (share 0.77 or more) carries 11.5 mA or more,
  # 6.5 sd of the current sensors' 1 mA noise from the band. The healthy actuator carries about
  # 28 mA in a quiet hold, 0.2-0.5 A on the pilot
  coil_share_min_current: 0.015
  coil_open_current: 0.005  # A: 5 sd of the current sensors' noise
  # s: an open coil's current is gone in the sample after the break; an offset that cancels the
  # current is reached gradually as the current moves (docs/fusion.md, "Open coil")
  coil_open_transition: 0.02
  # A: a lane that follows the others (an offset cancelling the current: slope 1) leaves the
  # 5 mA band after 10 mA of their change; 20 mA is 20 sd of the current noise. An open coil
  # found at null current (the others near 0 at the break) is named once they carry current
  coil_open_spread: 0.02
  # the coil fits (parity node: coil j's current against the others' median, 0.1 s memory,
  # restarted at a fault's jump): the slope is R_others / R_j, tested against the coil band
  # (1 / coil_high to 1 / coil_low), the intercept against coil_offset_band, each by z of its sd.
  # Per evaluation, i.e. per residual frame (1 kHz), as the parity node's own tests (1e-7)
  coil_fit_false_alarm: 1.0e-7
  # s: 20 frames, past the coil's L/R transient at a fault's onset (0.5 ms) and the fit's restart
  coil_fit_confirm: 0.02
  # A: 10 sd of the current sensors' noise; a 1 V coil voltage offset moves the current by
  # 0.1 A, the smallest current-sensor fault of the suites is 0.05 A
  coil_offset_band: 0.01

fusion:  # fdi_fusion.fusion.FusionOptions: from symptoms to decisions
  min_excitation: 0.5  # support the EKF's coil resistances need before they feed the parity model
  # the EKF's input standard deviation over 1 s below which parameter updates pause (adaptive
  # scheme): DDV mean coil voltage (V); cylinders spool position (m, 2 % of the stroke)
  excitation_threshold: {ddv: 0.2, cyl1: 2.0e-5, cyl2: 2.0e-5}
  shift_min: 0.05  # relative R_j change that names the lane of a current sensor fault (R_j = U/i)
  # s a candidate must stay the best match before it is decided: the lanes' residuals confirm
  # one by one within a few ms, so a pattern is read once it has settled
  isolation_delay: 0.05
  ekf_isolation_delay: 0.3  # s for EKF-only DDV candidates (the parity evidence is faster)
  # s for parity-only coil candidates: a current sensor fault first looks like a coil fault in
  # lane j's residual, its U-independent symptom confirms some 70 ms later
  coil_isolation_delay: 0.12
  # s after a gating restart of the DDV filter during which its symptoms are not used. 1 s, the
  # DDV filter's warm-up: at the first value, 3 s (never measured), a second fault in those 3 s
  # waited for their end; at 1 s the multi suite's second faults 1.5 s after the first went from
  # 15 to 18 of 24 right (2026-12-23); the full, CI, steps and soak suites and the 3 s and 6 s
  # multi runs decided the same as at 3 s, one friction 0.43 s sooner (docs/evaluation.md)
  ekf_settle: 1.0
  # s of input excitation (excitation_threshold) a filter must have seen before its symptoms are
  # used: a cylinder filter started in a quiet hold converges onto a far too high leakage with a
  # small sd (the null flow of the valve and the leakage are not separable without spool motion)
  ekf_warmup: {ddv: 1.0, cyl1: 3.0, cyl2: 3.0}
