# A platform whose inertia is 1e-9 kg m² (a unit slip): H_c's scales span more
# than double precision factors, and the error says which scales, not that
# a tension weight is missing.
name: hessian_out_of_scale
motion: spatial
gravity: [0, 0, -9.81]
platform:
  mass: 12.0
  center_of_mass: [0, 0, 0]
  inertia: [1.0e-9, 1.0e-9, 1.0e-9]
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
