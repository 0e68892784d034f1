//! The plant's equations of motion (the module docs of [`super`]): the
//! cables' tensions from the state (geometry, pulleys, viscoelastic
//! branches), the rigid body's, the drives' and the branches' derivatives,
//! and one RK4 step.

use super::*;

impl Plant {
    /// The geometric length from the pulley's entry (the drawing point
    /// when there are no pulleys) to `attachment`, and the unit vector
    /// from the attachment along the cable.
    pub(super) fn drawing(&self, i: usize, attachment: Vector3<f64>) -> (f64, Vector3<f64>) {
        match self.pulleys.get(i) {
            Some(pulley) => {
                let exit = pulley.exit(attachment);
                let unit = (exit.point - attachment) / exit.span.max(1e-12);
                (exit.wrapped + exit.span, unit)
            }
            None => {
                let vector = self.robot.cables[i].frame - attachment;
                let length = vector.norm().max(1e-12);
                (length, vector / length)
            }
        }
    }

    /// Tensions and the unit vectors and lever arms (about the centre of mass).
    pub(super) fn cable_forces(
        &self,
        s: &State,
    ) -> (DVector<f64>, Vec<Vector3<f64>>, Vec<Vector3<f64>>) {
        let forces = self.cable_states(s);
        (
            DVector::from_iterator(forces.len(), forces.iter().map(|c| c.tension)),
            forces.iter().map(|c| c.unit).collect(),
            forces.iter().map(|c| c.arm).collect(),
        )
    }

    fn cable_states(&self, s: &State) -> Vec<CableState> {
        let robot = &self.robot;
        let per_radian = robot.drives.length_per_motor_radian();
        let p = s.com - s.rotation * robot.center_of_mass;
        let ea = self.params.cable_stiffness;
        robot
            .cables
            .iter()
            .enumerate()
            .map(|(i, cable)| {
                let attachment = p + s.rotation * cable.platform;
                let (length, unit) = self.drawing(i, attachment);
                let arm = attachment - s.com;
                let point_velocity = s.velocity + s.omega.cross(&arm);
                let length_rate = -unit.dot(&point_velocity);
                let unstretched =
                    (self.unstretched_at_zero[i] + per_radian * s.motor_angle[i]).max(1e-6);
                let unstretched_rate = per_radian * s.motor_velocity[i];
                let mut tension = 0.0;
                let mut strain_rate = 0.0;
                if length > unstretched {
                    let relaxing: f64 = s.branch_stress.row(i).sum();
                    let elastic = ea * (length - unstretched) / unstretched + relaxing;
                    let damping = self.params.cable_damping * (length_rate - unstretched_rate);
                    tension = (elastic + damping).max(0.0);
                    // ε̇ of ε = (l − L)/L; a slack cable's material is not strained.
                    strain_rate = (length_rate * unstretched - length * unstretched_rate)
                        / (unstretched * unstretched);
                }
                CableState {
                    tension,
                    unit,
                    arm,
                    strain_rate,
                }
            })
            .collect()
    }

    pub(super) fn derivative(&self, s: &State) -> Derivative {
        let robot = &self.robot;
        let mass = robot.mass + self.payload_now;
        let cables = self.cable_states(s);
        let tensions = DVector::from_iterator(cables.len(), cables.iter().map(|c| c.tension));
        let units: Vec<_> = cables.iter().map(|c| c.unit).collect();
        let arms: Vec<_> = cables.iter().map(|c| c.arm).collect();
        let mut force = robot.gravity * mass;
        let mut moment = Vector3::zeros();
        for i in 0..robot.cable_count() {
            let f = units[i] * tensions[i];
            force += f;
            moment += arms[i].cross(&f);
        }
        let inertia_world = s.rotation * robot.inertia * s.rotation.transpose();
        let gyroscopic = s.omega.cross(&(inertia_world * s.omega));
        let mut accel = force / mass;
        let mut alpha = match robot.motion {
            Motion::Spatial => inertia_world
                .try_inverse()
                .map_or_else(Vector3::zeros, |inv| inv * (moment - gyroscopic)),
            Motion::Planar => Vector3::new(0.0, 0.0, moment[2] / robot.inertia[(2, 2)]),
        };
        if robot.motion == Motion::Planar {
            accel[2] = 0.0;
            alpha[0] = 0.0;
            alpha[1] = 0.0;
        }
        let m = robot.cable_count();
        let vmax = robot.drives.max_motor_velocity;
        let amax = self.params.max_motor_acceleration;
        let tau = self.params.winch_time_constant.max(1e-6);
        let mut drive_integral = DVector::zeros(m);
        let motor_accel = match &self.params.hardware.drive {
            None => DVector::from_fn(m, |i, _| {
                let target = self.commands[i].clamp(-vmax, vmax);
                ((target - s.motor_velocity[i]) / tau).clamp(-amax, amax)
            }),
            Some(d) => {
                let (kp, ki) = drive_gains(d, &self.params);
                let per_radian = robot.drives.length_per_motor_radian();
                DVector::from_fn(m, |i, _| {
                    let w = s.motor_velocity[i];
                    let error = self.commands[i].clamp(-vmax, vmax) - w;
                    let demanded = kp * error + ki * s.drive_integral[i];
                    let torque = demanded.clamp(-d.torque_limit, d.torque_limit);
                    // Conditional integration: no wind-up at the torque limit.
                    let saturated = demanded != torque && error * demanded > 0.0;
                    drive_integral[i] = if saturated { 0.0 } else { error };
                    let friction = d.viscous_friction * w
                        + d.coulomb_friction * (w / d.friction_speed.max(1e-9)).tanh();
                    (torque + per_radian * tensions[i] - friction) / d.rotor_inertia
                })
            }
        };
        let ea = self.params.cable_stiffness;
        let branch_stress = DMatrix::from_fn(m, MAX_BRANCHES, |i, k| {
            match self.params.hardware.relaxation[k] {
                Some(b) => {
                    b.fraction * ea * cables[i].strain_rate
                        - s.branch_stress[(i, k)] / b.time_constant.max(1e-6)
                }
                None => 0.0,
            }
        });
        Derivative {
            com: s.velocity,
            rotation: skew(&s.omega) * s.rotation,
            velocity: accel,
            omega: alpha,
            motor_angle: s.motor_velocity.clone(),
            motor_velocity: motor_accel,
            drive_integral,
            branch_stress,
        }
    }

    pub(super) fn rk4(&mut self, h: f64) {
        let s0 = self.state.clone();
        let k1 = self.derivative(&s0);
        let s1 = offset(&s0, &k1, h / 2.0);
        let k2 = self.derivative(&s1);
        let s2 = offset(&s0, &k2, h / 2.0);
        let k3 = self.derivative(&s2);
        let s3 = offset(&s0, &k3, h);
        let k4 = self.derivative(&s3);
        let combine = |a: &Derivative, b: &Derivative, c: &Derivative, d: &Derivative| Derivative {
            com: (a.com + 2.0 * b.com + 2.0 * c.com + d.com) / 6.0,
            rotation: (a.rotation + 2.0 * b.rotation + 2.0 * c.rotation + d.rotation) / 6.0,
            velocity: (a.velocity + 2.0 * b.velocity + 2.0 * c.velocity + d.velocity) / 6.0,
            omega: (a.omega + 2.0 * b.omega + 2.0 * c.omega + d.omega) / 6.0,
            motor_angle: (&a.motor_angle
                + 2.0 * &b.motor_angle
                + 2.0 * &c.motor_angle
                + &d.motor_angle)
                / 6.0,
            motor_velocity: (&a.motor_velocity
                + 2.0 * &b.motor_velocity
                + 2.0 * &c.motor_velocity
                + &d.motor_velocity)
                / 6.0,
            drive_integral: (&a.drive_integral
                + 2.0 * &b.drive_integral
                + 2.0 * &c.drive_integral
                + &d.drive_integral)
                / 6.0,
            branch_stress: (&a.branch_stress
                + 2.0 * &b.branch_stress
                + 2.0 * &c.branch_stress
                + &d.branch_stress)
                / 6.0,
        };
        let mut next = offset(&s0, &combine(&k1, &k2, &k3, &k4), h);
        if !next.is_finite() {
            // Kept as it is: `diverged` reports it and `advance` stops.
            self.state = next;
            return;
        }
        next.rotation = orthonormalised(&next.rotation);
        self.state = next;
    }
}

impl State {
    pub(super) fn is_finite(&self) -> bool {
        self.com.iter().all(|v| v.is_finite())
            && self.rotation.iter().all(|v| v.is_finite())
            && self.velocity.iter().all(|v| v.is_finite())
            && self.omega.iter().all(|v| v.is_finite())
            && self.motor_angle.iter().all(|v| v.is_finite())
            && self.motor_velocity.iter().all(|v| v.is_finite())
            && self.drive_integral.iter().all(|v| v.is_finite())
            && self.branch_stress.iter().all(|v| v.is_finite())
    }
}

fn offset(s: &State, d: &Derivative, h: f64) -> State {
    State {
        com: s.com + d.com * h,
        rotation: s.rotation + d.rotation * h,
        velocity: s.velocity + d.velocity * h,
        omega: s.omega + d.omega * h,
        motor_angle: &s.motor_angle + &d.motor_angle * h,
        motor_velocity: &s.motor_velocity + &d.motor_velocity * h,
        drive_integral: &s.drive_integral + &d.drive_integral * h,
        branch_stress: &s.branch_stress + &d.branch_stress * h,
    }
}

/// One cable's state of force.
struct CableState {
    tension: f64,
    /// From the attachment point along the cable.
    unit: Vector3<f64>,
    /// From the centre of mass to the attachment point.
    arm: Vector3<f64>,
    /// ε̇ of the taut cable (0 when slack).
    strain_rate: f64,
}

/// (k_p, k_i) of a drive's velocity loop: J/τ_v and k_p/(4 τ_v).
pub(super) fn drive_gains(d: &DriveDynamics, params: &PlantParams) -> (f64, f64) {
    let tau = params.winch_time_constant.max(1e-4);
    let kp = d.rotor_inertia / tau;
    (kp, kp / (4.0 * tau))
}
