# A realistic plant (`cdpr simulate --fidelity realistic`) of one's own with
# values out of range, a branch without its time constant, a unit in a
# number, a torque limit without a drive and an unknown key: each reported
# where it stands.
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
    tension: 3.3e-3
    tension_rate: 0.3
drives:
  drum_radius: 0.03
  gear_ratio: 10
plant:
  realistic:
    actuation_delay: 2          # above the 1 s the plant takes
    rotor_inertia: 0            # ideal velocity-source winches …
    torque_limit: 30            # … have no torque limit
    creep:
      - { fraction: 0.35, time_constant: 1.6 }
      - { fraction: 0.4 }       # no time constant
  model_error:
    cable_stiffness: 1.5        # EA would be negative
    homing: 1 mm                # not a number
    anchors: 0.003              # not a field
