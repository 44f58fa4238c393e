"""fdi_fusion: the paper's EKF-to-parity coupling (section 5) and the fault decisions.

ROS-free core: ``catalog`` (components, fault classes), ``detectors`` (parameter tests, CUSUM,
chi-square, confirmation and latching), ``evidence`` (symptoms from EKF estimate frames and
parity residual frames), ``signatures`` (the fault signature matrix and isolation), ``fusion``
(the decision core with the coupling schemes). ROS wrapper: ``nodes/fusion_node`` (issue 5).
"""
