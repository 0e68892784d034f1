# A compact 8-cable spatial robot that exercises what the other bundled
# robots do not: a centre of mass away from the reference point, a full
# inertia matrix, a tilted home pose, h_c = 2 < h_p = 8, a 20 ms period,
# z of eq. (9) from the load pins, a tight QP iteration cap, and drives
# that count encoder steps, some of them mounted the other way round, and
# cable stretch in the length model.
name: gantry8
motion: spatial
gravity: [0, 0, -9.81]
platform:
  mass: 12.0
  center_of_mass: [0.01, -0.02, 0.04]
  inertia:
    - [0.80, 0.05, 0.02]
    - [0.05, 0.90, -0.03]
    - [0.02, -0.03, 1.00]
cables:
  - { frame: [-1.6, -1.4, 2.5], platform: [-0.12, 0.10, 0.08] }
  - { frame: [-1.5, -1.2, 0.1], platform: [-0.12, 0.10, -0.10] }
  - { frame: [-1.5, 1.2, 0.1], platform: [-0.12, -0.10, -0.12] }
  - { frame: [-1.6, 1.4, 2.5], platform: [-0.09, -0.13, 0.10] }
  - { frame: [1.6, 1.4, 2.5], platform: [0.12, -0.10, 0.09] }
  - { frame: [1.5, 1.2, 0.1], platform: [0.09, -0.13, -0.12] }
  - { frame: [1.5, -1.2, 0.1], platform: [0.12, 0.10, -0.10] }
  - { frame: [1.6, -1.4, 2.5], platform: [0.12, 0.10, 0.08] }
tension: { min: 20.0, max: 300.0 }
home: [0.1, -0.05, 1.0, 0.02, -0.03, 0.05]
mpc:
  dt: 0.02
  prediction_horizon: 8
  control_horizon: 2
  # Weights, disturbance gain and tension loop from `cdpr tune robots/gantry8.yaml`
  # (the derived defaults track pick-and-place to 13 mm here, these to 0.7 mm).
  weights:
    tension_rate: 0.3827
    tension: 1.148e-4
    state: [6.343e6, 6.836e6, 1.199e7, 8.04e6, 8.04e6, 8.04e6, 15860, 17090, 29970, 20100, 20100, 20100]
  # Half what `cdpr tune` found (0.1813): `cdpr check` found the loop lightly
  # damped (ζ 0.048 at 11.6 Hz) at one workspace pose and offered this;
  # ζ ≥ 0.075 everywhere, pick-and-place 0.60 mm, payload 0.94 mm.
  disturbance_gain: 0.09065
  qp_max_iterations: 24
  previous_tension: measured
drives:
  drum_radius: 0.04
  gear_ratio: 12
  max_motor_velocity: 500
  counts_per_revolution: 4096
  direction: [1, -1, 1, -1, 1, 1, -1, 1]
  tension_sensor_range: [-10, 500]
  fault_hold_time: 0.2
  cable_stiffness: 2e5        # EA, N: lengths from paid-out cable and the load pins
tension_loop:
  kp: 4.922e-4
  ki: 0.001231
forward_kinematics:
  max_iterations: 25
  tolerance: 1e-11
  residual_limit: 0.005
