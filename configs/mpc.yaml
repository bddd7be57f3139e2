# Example `mpc:` section (include/g2p/mpc/mpc_controller.h, MpcConfig). Every key is optional;
# absent keys take the defaults shown here.
mpc:
  horizon: 30        # steps of dt (3 s)
  dt: 0.1            # s, the 10 Hz control period
  warm_max_iterations: 20   # cap of a warm-started cycle (cold cycles: solver.max_iterations)
  limits:
    v_min: -0.2      # m/s
    v_max: 0.8       # m/s
    w_max: 1.2       # rad/s
    accel_enabled: false
    a_max: 1.0       # m/s^2
    alpha_max: 3.0   # rad/s^2
  footprint:         # 0.6 x 0.5 m base covered by 3 circles of radius 0.27 m
    length: 0.6
    width: 0.5
    x_offset: 0.0
    circles: 3
  costs:
    goal: {enabled: true, weight: 1.0, time_power: 1.0, terminal_weight: 10.0, delta: 0.3}
    collision: {enabled: true, weight: 300.0, margin: 0.1, buffer: 0.15}
    control: {enabled: true, weight: 0.2, v_weight: 1.0, w_weight: 0.5}
    smoothness: {enabled: false, weight: 0.5, w_scale: 0.5}
  solver:
    max_iterations: 100
    grad_norm_threshold: 1.0e-4
    relative_grad_norm_threshold: 0.0
    obj_step_threshold: 1.0e-8
    inputs_step_threshold: 0.0
    alpha_0: 1.0
    alpha_min: 5.0e-5
    regularization_min: 1.0e-9
    regularization_max: 1.0e+8
