# Example config of `mpc plan` and `bench mpc`: the robot and the `mpc:` section
# (include/g2p/mpc/mpc_controller.h, MpcConfig). Every key is optional; absent keys take the
# defaults shown here (`mpc plan`'s: global_path.enabled is true for it, false in a project
# config, where the policies drive as before unless their config turns it on).
robot:               # the robot planned for (g2p/core/robot.h; in a project config: sim.robot)
  length: 0.6        # m, base along x
  width: 0.5         # m
  base_height: 0.35  # m
  x_offset: 0.0      # m, base centre ahead of base_link
  v_max: 1.0         # m/s
  v_min: -0.2        # m/s
  w_max: 1.2         # rad/s
  a_max: 1.0         # m/s^2
  alpha_max: 3.0     # rad/s^2
  dt: 0.1            # s, the 10 Hz control period (one MPC step)
mpc:
  horizon: 30        # steps of the robot's dt (3 s)
  warm_max_iterations: 20   # cap of a warm-started cycle (cold cycles: solver.max_iterations)
  accel_limits: false       # also bound each step's change by a_max, alpha_max
  footprint_circles: 3      # 0.6 x 0.5 m base covered by 3 circles of radius 0.27 m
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
  global_path:       # a global route for the MPC (include/g2p/mpc/global_path.h): A* on the grid
                     # inflated by `inflation`, the MPC's target a carrot `lookahead` m along it
    enabled: true        # `mpc plan` on a map (--no-global-path: the MPC alone)
    allow_unknown: false # unknown cells are lethal (--allow-unknown plans through them)
    inflation: 0.4       # m, clearance of the path's cells (the base's disc radius is 0.39 m)
    cost_weight: 3.0     # extra cost factor at the inflation radius: prefer clearance
    cost_decay: 3.0      # 1/m, decay of that cost with clearance (Nav2's cost_scaling_factor)
    lookahead: 1.5       # m along the path from the closest point to the MPC's target
