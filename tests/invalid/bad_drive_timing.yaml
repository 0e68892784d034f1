# Drive timings the controller cannot compensate: a negative delay, a lag
# far outside its range and a hold time beyond any (one message each, not
# two) and a load-pin filter of 20 control periods (at most 10).
name: planar4
motion: planar
gravity: [0, -9.81]
platform:
  mass: 5.0
  center_of_mass: [0, 0]
  inertia: 0.075
cables:
  - { frame: [-2.0, -1.5], platform: [-0.15, 0.15] }
  - { frame: [2.0, -1.5], platform: [0.15, 0.15] }
  - { frame: [2.0, 1.5], platform: [0.15, -0.15] }
  - { frame: [-2.0, 1.5], platform: [-0.15, -0.15] }
tension: { min: 10.0, max: 200.0 }
home: [0, 0, 0]
mpc:
  dt: 0.01
  prediction_horizon: 6
  control_horizon: 3
  weights:
    state: [2e7, 2e7, 2e7, 1e-3, 1e-3, 1e-3]
    tension: 3.3e-3
    tension_rate: 0.3
drives:
  drum_radius: 0.03
  gear_ratio: 10
  fault_hold_time: 1e300         # its range only, not its period count too
  actuation_delay: -0.01
  velocity_time_constant: 1e300   # one message (its range), not a second one counting periods
  load_pin_filter: 0.2
