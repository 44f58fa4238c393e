"""actuator_sim: the physics of the actuator (one source of truth), its faults and its simulation.

ROS-free core modules: parameters, ddv (eq. 1), cylinder (eq. 2), plant, integrator, sensors,
electronics, faults, profiles, scenario, simulator, bag_io. ROS wrappers: nodes/, tools/.
"""
