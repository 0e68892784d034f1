# Numbers an f64 cannot hold: a subnormal, an underflow to 0, an overflow to infinity, a count past 1e9.
name: planar4
motion: planar
gravity: [0, -9.81]
platform:
  mass: 4.9e-324
  center_of_mass: [0, 0]
  inertia: 1e400
cables:
  - { frame: [-2.0, -1.5], platform: [-0.15, 0.15] }
  - { frame: [2.0, -1.5], platform: [0.15, 0.15] }
  - { frame: [2.0, 1.5], platform: [0.15, -0.15] }
  - { frame: [-2.0, 1.5], platform: [-0.15, -0.15] }
tension: { min: 10.0, max: 200.0 }
home: [0, 0, 0]
mpc:
  dt: 0.01
  prediction_horizon: 99999999999999999999
  control_horizon: 3
  weights:
    state: [2e7, 2e7, 2e7, 1e-3, 1e-3, 1e-3]
    tension: 3.3e-3
    tension_rate: 0.3
drives:
  drum_radius: 1e-400
  gear_ratio: 10
