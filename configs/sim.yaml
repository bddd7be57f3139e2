# The simulated study room (sim) and scenario randomization, with every default spelled out.
#   gesture2path sim --config configs/sim.yaml --scenario left --participant 3 --out out/sim_left
#   gesture2path bench sim --config configs/sim.yaml --json
# Any key can be overridden on the command line, e.g. --set sim.camera.resolution=256.
sim:
  room:                        # centred on the world origin; the robot crosses along x
    width: 12.0                # m along x
    depth: 9.0                 # m along y
    wall_height: 3.0
    wall_thickness: 0.2
    floor_tile: 1.0            # m per checker tile
    floor_rgb1: [0.62, 0.60, 0.56]
    floor_rgb2: [0.52, 0.50, 0.47]
    wall_rgb: [0.85, 0.84, 0.80]
    pillars: []                # e.g. [{x: 3.0, y: 2.5, radius: 0.3, height: 3.0}]
    tables: []                 # e.g. [{x: -2.0, y: -3.0, yaw_deg: 20, length: 1.2, width: 0.7, height: 0.75}]
    map_yaml: ""               # e.g. configs/maps/atrium.yaml: walls from a map_server map instead
    map_occupied_threshold: 65
  robot:                       # the one robot description: the simulator, every MPC and the judge
    length: 0.6                # m, rectangular base
    width: 0.5
    base_height: 0.35
    x_offset: 0.0              # m, base centre ahead of base_link
    v_max: 1.0                 # m/s
    v_min: -0.2
    w_max: 1.2                 # rad/s
    a_max: 1.0                 # m/s^2
    alpha_max: 3.0             # rad/s^2
    dt: 0.1                    # s, control period (10 Hz): a simulator step and an MPC step
    noise_v_std: 0.0           # actuation noise, m/s
    noise_w_std: 0.0           # rad/s
    moving_threshold: 0.05     # m/s: the gesture clock starts when the robot first exceeds this
    rgb: [0.20, 0.22, 0.25]
  camera:
    enabled: true
    resolution: 64             # the paper used 256
    height: 1.3                # m
    forward: 0.15              # m ahead of the base centre
    fovy_deg: 50.0
    tilt_deg: -6.0
  lidar:
    enabled: true
    beams: 360
    range_max: 10.0
    range_min: 0.05
    heights: [0.45, 1.05]      # scan planes (legs, torso), projected into one grid
    forward: 0.0
    noise_std: 0.01            # m
    dropout: 0.0
  occupancy:
    size: 256                  # cells per side, egocentric, robot at the centre facing up
    resolution: 0.05           # m per cell
  render:
    shadows: false             # shadows and multisampling cost ~10x on the CPU renderer
    multisamples: 0
    headlight: 0.45
    numslices: 12
    numstacks: 6
    skybox: true
  person:
    idle_amplitude: 1.0        # idle sway; 0 = statue
    turn_rate_deg: 150.0       # follow: turn over the left shoulder
scenario:
  person_x: [-0.3, 0.3]        # m, person near the room centre
  person_y: [-0.3, 0.3]
  start_distance: [4.6, 5.2]   # m behind the person (-x)
  start_lateral: [-0.4, 0.4]
  goal_distance: [4.6, 5.2]    # m beyond the person (+x)
  goal_lateral: [-0.4, 0.4]
  start_heading_jitter_deg: 8.0
  person_facing_jitter_deg: 8.0
  distractor_probability: 0.5  # gesture none: a motion that is not a gesture, this often ...
  distractors: [touch_face, cross_arms, shift, wave_away]  # ... drawn from these, equally likely
  goal_radius: 0.5
  follow_end_fraction: 0.75    # follow end region along person -> goal ...
  follow_end_lateral: 1.2      # ... shifted to the person's original left
  follow_end_radius: 0.8
