# Named catch scenarios (catchbot.scenario.Scenario). `Defaults` is the physical catch: a solid
# rubber ball, padded hands, the human arm's joint ranges, a joint-space reach to the catch pose
# whose roll keeps the ball's path clear of the arm, a cupped hand (catchbot/contact.py,
# catchbot/planning.py), the shoulder within its human ranges, on a continuous plant under
# Drake's error-controlled CENIC integrator, which resolves the ball's 3 ms bounce (catchbot
# bounce). The others change one thing each. Load with catchbot.scenario.load_scenario(name).
Defaults: {}

PointContact:
  contact:
    model: point

# The defaults on a discrete SAP plant at 1 ms, the default before CENIC: twice as fast, but its
# step damps the ball's bounces (a rebound of 0.36 on a rigid surface where the contact law
# gives 0.70) and its tracking errors move 10 % when the step is halved (catchbot convergence
# --scenario Discrete).
Discrete:
  plant:
    time_step: 0.001

# The discrete plant at a quarter of that step.
FineStep:
  plant:
    time_step: 0.00025

# The thesis's own set-up, as the first sessions reproduced it: the soft foam ball on a rigid
# hand, open flat, the palm's roll by the thesis's rule, task-space cubics through the IK at
# every step, and the wide joint ranges its catch poses need (they fold the wrist back past any
# human's), without the shoulder's ranges. Its verdicts depend on the step (catchbot convergence
# --scenario Thesis). It runs on the discrete 1 ms plant, as it was measured.
Thesis:
  arm_feedforward: false
  apply_torque_limits: false
  body: false
  plant:
    time_step: 0.001
  contact:
    ball_material: foam_ball
    hand_material: rigid
  plan:
    path_space: task
    catch_rolls_deg: [0.0]
    roll_choice: first
    shoulder_ranges: false
  joint_limits: wide
  grasp:
    preshape_fraction: 0.0
    turn_cup: false

# The thesis's set-up with its own IK (Newton-Raphson, forward-difference Jacobian).
ThesisIk:
  arm_feedforward: false
  apply_torque_limits: false
  body: false
  plant:
    time_step: 0.001
  contact:
    ball_material: foam_ball
    hand_material: rigid
  plan:
    path_space: task
    catch_rolls_deg: [0.0]
    roll_choice: first
    shoulder_ranges: false
  joint_limits: wide
  grasp:
    preshape_fraction: 0.0
    turn_cup: false
  ik:
    method: thesis

# The defaults with the motors unlimited (the defaults before 2026-12-24's second session; the
# defaults clamp every motor to sdf/actuator_limits.yaml).
NoTorqueLimits:
  apply_torque_limits: false

# The arm alone, without the body it belongs to (sdf/body.sdf): the defaults before
# 2026-12-25's second session.
NoBody:
  body: false

# The body welded, as it was before the waist (catchbot.planning.waist): the defaults before
# 2026-12-25's third session.
NoWaist:
  waist:
    limit_deg: 0.0

# What a camera would see, in air: air drag on the ball; positions at 100 Hz, 30 ms late, 5 mm
# of noise per axis (catchbot.sensing); a Kalman filter with drag, re-planning during the flight.
Camera:
  drag:
    enabled: true
  sensing:
    mode: camera
    rate_hz: 100.0
    latency_s: 0.03
    noise_m: 0.005

# The defaults with a cushioning catch: the palm meets the ball moving along it at 0.35 of its
# speed, after a 5 cm run-up, and brakes to rest over 10 cm (catchbot.planning.cushion_motion).
Cushion:
  plan:
    cushion_speed_fraction: 0.35
    cushion_stroke_m: 0.1
    cushion_runup_m: 0.05

# The defaults with a flat open hand (Appendix A's): the digits wait open, not a third closed.
# The default before the cupped hand; the README's tables measured then are its.
FlatHand:
  grasp:
    preshape_fraction: 0.0
    turn_cup: false

# What a good catcher does: the planned motion's torques fed forward to the PD and the palm moving
# with the ball as it meets it (Cushion's), with the defaults' cupped hand.
Catcher:
  arm_feedforward: true
  plan:
    cushion_speed_fraction: 0.35
    cushion_stroke_m: 0.1
    cushion_runup_m: 0.05

# Thesis section 7.2: the caught ball thrown back to where it was thrown from (catchbot.throwing).
ThrowBack:
  throw:
    enabled: true
