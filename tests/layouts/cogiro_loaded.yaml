# CoGiRo carrying 400 kg (its published payload is up to 500 kg): the
# geometry and limits of cogiro.yaml, the platform 491 kg with the load at
# its centre of mass (inertia scaled with the mass). Core fields only.
# The heavy end of the family: the reason the derived tension loop is
# α = 1/8 with a slow integral (see cdpr_reference::tuning).
name: cogiro_loaded
motion: spatial
gravity: [0, 0, -9.81]
platform:
  mass: 491.058
  center_of_mass: [-0.034, -0.013, 0.264]
  inertia: [[197.4, -2.443, 16.24], [-2.443, 194.0, -8.299], [16.24, -8.299, 137.2]]
cables:
  - { frame: [-7.1775, -5.4361, 5.3911], platform: [0.5032, -0.4928, 0.0] }
  - { frame: [-7.4594, -5.1504, 5.3999], platform: [-0.5097, 0.3508, 0.9976] }
  - { frame: [-7.3911, 5.1940, 5.3976], platform: [-0.5032, -0.2700, 0.0] }
  - { frame: [-7.1026, 5.4753, 5.4094], platform: [0.4960, 0.3561, 0.9996] }
  - { frame: [7.2398, 5.3759, 5.4093], platform: [-0.5032, 0.4928, 0.0] }
  - { frame: [7.5208, 5.0851, 5.4200], platform: [0.4998, -0.3404, 0.9991] }
  - { frame: [7.4461, -5.2539, 5.3874], platform: [0.5021, 0.2750, -0.0007] }
  - { frame: [7.1608, -5.5342, 5.3973], platform: [-0.5045, -0.3463, 0.9976] }
tension: { min: 100, max: 5000 }
home: [0, 0, 2.0, 0, 0, 0]
