plant:
  time_step: 0.0
  use_sampled_output_ports: true
  penetration_allowance: 0.001
  stiction_tolerance: 0.0001
  contact_model: hydroelastic_with_fallback
  discrete_contact_approximation: lagged
  sap_near_rigid_threshold: 1.0
  contact_surface_representation: polygon
  adjacent_bodies_collision_filters: true
simulator_config:
  integration_scheme: cenic
  max_step_size: 0.002
  accuracy: 1.0e-05
  use_error_control: true
  start_time: 0.0
  target_realtime_rate: 0.0
  publish_every_time_step: false
contact:
  model: point
  ball_material: ''
  hand_material: ''
  ball: {}
  hand: {}
  digits: {}
  digit_bones: true
drag:
  enabled: true
  air_density_kg_m3: 1.204
  drag_coefficient: 0.47
  on_continuous_plant: joint_damping
sensing:
  mode: camera
  rate_hz: 100.0
  latency_s: 0.03
  noise_m: 0.005
  dropout: 0.0
  filter_drag: true
  replan_tolerance_m: 0.005
  min_measurements: 5
  max_catch_sigma_m: 0.02
random_seed: 0
ik:
  method: robust
  tolerance: 0.00025
  max_iterations: 50
  fd_step: 0.12
  damping: 0.001
  max_step: 0.3
  respect_joint_limits: true
  min_iterations: 1
plan:
  hold_s: 0.2
  drop_duration_s: 1.0
  drop_euler_offset: [0.3, 0.2, -2.5]
  drop_position_T: [0.3, -0.3, -0.35]
  side_T: [-1.0, 0.0, 0.0]
  path_space: joint
  catch_rolls_deg: [0.0, 30.0, 60.0, 90.0, 120.0, 150.0, 180.0, -150.0, -120.0, -90.0,
    -60.0, -30.0]
  roll_choice: best
  min_clearance_m: 0.01
  min_body_clearance_m: 0.01
  catch_point: path
  path_step_s: 0.01
  path_min_lead_s: 0.2
  plane_min_lead_s: 0.0
  path_candidates: 6
  path_facing_deg: 10.0
  position_check: true
  facing_seeds: 8
  facing_enough_deg: 1.0
  cushion_speed_fraction: 0.0
  cushion_stroke_m: 0.1
  cushion_runup_m: 0.04
  check_torques: true
  shoulder_ranges: true
arm_gains:
  kp: [1200.0, 1000.0, 1500.0, 1000.0, 600.0, 500.0]
  kd: [5.0, 3.0, 5.0, 3.0, 2.0, 2.0]
arm_feedforward: true
hand_feedforward: false
hand_feedforward_max_slant_deg: 180.0
hand_gains:
  kp: 1.0
  kd: 0.02
grasp:
  close_lead_s: 0.02
  release_pause_s: 0.0
  open_duration_s: 0.2
  squeeze_rad: 0.3
  preshape_fraction: 0.3
  turn_cup: true
  cup_wall_fraction: 0.85
control_period_s: 0.001
min_duration_s: 2.2
settle_time_s: 1.0
bin_position: [0.3, 0.4, -0.8]
floor_z: -1.2
apply_torque_limits: true
waist:
  limit_deg: 40.0
  turn_fractions: [1.0, 0.5, 0.25, -0.25, -0.5, -1.0]
  min_shortfall_deg: 20.0
  min_gain_deg: 10.0
  max_speed_deg_s: 300.0
  settle_s: 0.03
  kp: 20000.0
  kd: 400.0
  effort_limit: 100.0
joint_limits: human
throw:
  enabled: false
  target_m: []
  tolerance_m: 0.15
  elevation_deg: 45.0
  elevation_rule: least_speed
  windup_s: 0.5
  swing_s: 0.15
  follow_through_s: 0.1
  palm_normal: load
  open_lead_s: 0.05
  max_joint_speed_rad_s: 15.0
  flight_allowance_s: 2.5
