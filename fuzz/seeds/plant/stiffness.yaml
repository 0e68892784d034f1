plant:
  cable_stiffness: 5.0e4
  cable_damping: 100
  integration_step: 1.0e-4
  load_pin_noise: 2.0
  seed: 7
