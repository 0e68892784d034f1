# Not a published robot: a layout built to be weak, kept because the derived
# tuning once failed on it. Eight cables from the corners of a 5 x 3.2 x 2.4 m
# box to the corners of a 0.3 x 0.2 x 0.2 m platform, which they leave almost
# radially, and a ninth pulling sideways: the cables see the platform's yaw
# at about 4 mm of cable per radian, so a misread tension moves the yaw
# estimate ~400 times as far as the tension it answers with can move the yaw
# (reference/src/tuning.rs, "what the estimate can see"), and Gauss-Newton's
# iterates oscillate about the least-squares pose in yaw or creep to it
# (reference/src/forward_kinematics.rs, "slow steps").
name: radial_box
motion: spatial
gravity: [0, 0, -9.81]
platform:
  mass: 12.0
  center_of_mass: [0, 0, 0]
  inertia: [0.5, 0.5, 0.5]
cables:
  - { frame: [-2.5, -1.6, 2.4], platform: [-0.15, -0.1, 0.1] }
  - { frame: [2.5, -1.6, 2.4], platform: [0.15, -0.1, 0.1] }
  - { frame: [2.5, 1.6, 2.4], platform: [0.15, 0.1, 0.1] }
  - { frame: [-2.5, 1.6, 2.4], platform: [-0.15, 0.1, 0.1] }
  - { frame: [-2.4, -1.5, 0.1], platform: [-0.15, -0.1, -0.1] }
  - { frame: [2.4, -1.5, 0.1], platform: [0.15, -0.1, -0.1] }
  - { frame: [2.4, 1.5, 0.1], platform: [0.15, 0.1, -0.1] }
  - { frame: [-2.4, 1.5, 0.1], platform: [-0.15, 0.1, -0.1] }
  - { frame: [0, 2, 1.2], platform: [0, 0.12, 0] }
tension: { min: 40.0, max: 900.0 }
home: [0, 0, 1.1, 0, 0, 0]
