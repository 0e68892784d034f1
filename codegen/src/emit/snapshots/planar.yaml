# The snapshot tests' planar robot: planar4's geometry with the shortest
# horizons (h_p 2, h_c 1), so that each emitter's output is short enough to read.
name: snapshot_planar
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
  prediction_horizon: 2
  control_horizon: 1
drives:
  drum_radius: 0.03
  gear_ratio: 10
