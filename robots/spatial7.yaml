# A spatial robot with minimal redundancy: 6 DOF, 7 cables (m = n + 1).
# Four upper cables from the corners of a 6 m x 5 m x 3 m frame and three
# lower ones from near the floor, each attached 60 degrees around the
# platform from its own corner (upper +60, lower -60) so that the cables
# also hold the yaw.
name: spatial7
motion: spatial
gravity: [0, 0, -9.81]
platform:
  mass: 15.0
  center_of_mass: [0, 0, 0]
  inertia: [0.5, 0.5, 0.6]
cables:
  - { frame: [2.1213, 1.7678, 3.0000], platform: [-0.0647, 0.2415, 0.1500] }
  - { frame: [-2.1213, 1.7678, 3.0000], platform: [-0.2415, -0.0647, 0.1500] }
  - { frame: [-2.1213, -1.7678, 3.0000], platform: [0.0647, -0.2415, 0.1500] }
  - { frame: [2.1213, -1.7678, 3.0000], platform: [0.2415, 0.0647, 0.1500] }
  - { frame: [0.0000, 2.5000, 0.2000], platform: [0.2165, 0.1250, -0.1500] }
  - { frame: [-2.5981, -1.2500, 0.2000], platform: [-0.2165, 0.1250, -0.1500] }
  - { frame: [2.5981, -1.2500, 0.2000], platform: [0.0000, -0.2500, -0.1500] }
tension: { min: 50.0, max: 350.0 }
home: [0, 0, 1.2, 0, 0, 0]
mpc:
  dt: 0.01
  prediction_horizon: 6
  control_horizon: 3
  # Weights, disturbance gain and tension loop from `cdpr tune robots/spatial7.yaml`
  # (the derived defaults carry the payload to 14.5 mm here, these to 8.7 mm).
  weights:
    tension_rate: 0.3333
    tension: 9.999e-5
    state: [9.386e6, 1.251e7, 2.134e7, 1.358e7, 1.358e7, 1.358e7, 3.754e5, 5.002e5, 8.538e5, 5.433e5, 5.433e5, 5.433e5]
  disturbance_gain: 0.09516
drives:
  drum_radius: 0.075
  gear_ratio: 25
  max_motor_velocity: 600
tension_loop:
  kp: 7.234e-4
  ki: 0.003617
