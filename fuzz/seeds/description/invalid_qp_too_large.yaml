# HRPCable (LIRMM): 6 DOF, 8 cables, fully constrained.
# Geometry, mass, drums and limits as published; the inertia is an estimate
# (none is published). The MPC weights are those of Santos et al., ICRA 2020;
# the paper does not give its sampling time: 10 ms is our choice.
name: hrpcable
motion: spatial
gravity: [0, 0, -9.81]
platform:
  mass: 23.0305
  center_of_mass: [0, 0, 0]
  inertia: [2.2, 2.2, 2.2]
cables:
  - { frame: [-4.1948, -1.7756, 3.0136], platform: [-0.2492, 0.2021, 0.1291] }
  - { frame: [-3.8532, -1.3288, 0.2429], platform: [-0.2483, 0.2021, -0.2112] }
  - { frame: [-3.7834, 1.3632, 0.2441], platform: [-0.2488, -0.2021, -0.2876] }
  - { frame: [-4.0968, 1.8087, 3.0151], platform: [-0.1909, -0.2743, 0.2230] }
  - { frame: [4.1016, 1.7823, 3.0206], platform: [0.2483, -0.2021, 0.2112] }
  - { frame: [3.7872, 1.3318, 0.2484], platform: [0.1887, -0.2749, -0.2987] }
  - { frame: [3.7722, -1.3400, 0.2488], platform: [0.2503, 0.2019, -0.2090] }
  - { frame: [4.0825, -1.7894, 3.0190], platform: [0.2482, 0.2021, 0.1291] }
tension: { min: 100.0, max: 400.0 }
home: [0, 0, 1.2, 0, 0, 0]
mpc:
  dt: 0.01
  prediction_horizon: 40
  control_horizon: 20
  weights:
    state: [2e7, 2e7, 3.3e7, 2e7, 2e7, 2e7, 1.2e-3, 0.6e-3, 0.6e-3, 0.6e-3, 1.3e-3, 0.6e-3]
    tension: 3.3e-3
    tension_rate: 0.3
drives:
  drum_radius: 0.075
  gear_ratio: 25
  max_motor_velocity: 600
