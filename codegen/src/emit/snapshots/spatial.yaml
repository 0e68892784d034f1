# The snapshot tests' spatial robot: spatial7's geometry (6 DOF, 7 cables)
# with an offset centre of mass and the shortest horizons (h_p 2, h_c 1).
name: snapshot_spatial
motion: spatial
gravity: [0, 0, -9.81]
platform:
  mass: 15.0
  center_of_mass: [0, 0, -0.05]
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
  prediction_horizon: 2
  control_horizon: 1
drives:
  drum_radius: 0.03
  gear_ratio: 10
