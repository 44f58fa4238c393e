"""actuator_ekf: continuous-discrete EKF parameter estimation for the actuator (paper section 3).

ROS-free core: ``estimator`` (the EKF with parameter states, eq. 3 and 6-9), ``models`` (the DDV
and cylinder filters built on actuator_sim's model functions), ``frames`` (measurement frames to
filter inputs). ROS wrapper: ``nodes/ekf_node``.
"""
