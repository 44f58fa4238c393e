"""actuator_parity: parity-space residual generation for the actuator's DDV (paper section 4).

ROS-free core: ``linear_model`` (linearized, discretized models from actuator_sim's Jacobians),
``parity`` (Chow-Willsky stacking and structured relations), ``design`` (the four residual
families), ``evaluation`` (recursive mean/variance, thresholds), ``generator`` (per-sample
residuals with bad-input handling). ROS wrapper: ``nodes/parity_node``.
"""
