# A relaxation the controller cannot use: a fraction without the cable
# stiffness it is a fraction of, and a time beyond the 10 s of a fast branch.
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
  relaxation_fraction: 0.25
  relaxation_time: 60
tension_loop:
  kp: 1e-3
