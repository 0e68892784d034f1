# A vertical planar robot: 4 cables from the corners of a 4 m x 3 m frame to
# a 0.3 m square platform, each to the platform corner above or below its
# own so that the cables hold the rotation as well as the position.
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
    tension: 9e-5      # the derived 3e-4 · tension_rate; see the note at the end
    tension_rate: 0.3
drives:
  drum_radius: 0.03
  gear_ratio: 10

# K_U is the derived value, not the paper's 3.3e-3: that pulls the tensions
# toward zero hard enough that the loop without bounds drifts (ρ 1.011 at the
# edge of the workspace, `cdpr check`); with 9e-5 it is stable at every
# analysed pose (ζ ≥ 0.13) and tracks better (0.22 mm, payload 0.46 mm).
