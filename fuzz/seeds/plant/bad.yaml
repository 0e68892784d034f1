platform:
  mass: -3
  inertia: [1, 2]
plant:
  integration_step: 1.0
  winch_time_constant: -1
