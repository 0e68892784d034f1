//! A property over random valid layouts with their core fields only:
//! accepted ⇒ judged stable by the linearised loop (at home and at every
//! pose `cdpr check` analyses) ⇒ holds home in simulation. Each case is a published layout (`tests/layouts/`) scaled in
//! size and mass, its anchors moved by up to 5 % of the frame, its tension
//! limits drawn around what holding the platform takes; a case the
//! validator refuses (home not wrench-feasible, say) proves nothing and is
//! skipped, but at least half of them must be accepted.

use cdpr_reference::robot::{Motion, Robot};
use cdpr_simulator::closed_loop::hold_error;
use cdpr_simulator::stability::{analyse, analysis_poses};
use cdpr_simulator::PlantParams;
use std::fmt::Write;

const CASES: usize = 12;
const BASES: &[&str] = &[
    "kntu_vertical",
    "ipanema",
    "caroca",
    "cogiro",
    "cable_robot_simulator",
];

/// xorshift64*: deterministic, no dependency.
struct Draw(u64);
impl Draw {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + self.unit() * (hi.ln() - lo.ln())).exp()
    }
    fn symmetric(&mut self, half: f64) -> f64 {
        (2.0 * self.unit() - 1.0) * half
    }
}

fn base(name: &str) -> Robot {
    let path = format!(
        "{}/../tests/layouts/{name}.yaml",
        env!("CARGO_MANIFEST_DIR")
    );
    cdpr_description::check_file(&path).unwrap().robot
}

fn list(v: impl IntoIterator<Item = f64>) -> String {
    let items: Vec<String> = v.into_iter().map(|x| format!("{x:e}")).collect();
    format!("[{}]", items.join(", "))
}

fn description(d: &mut Draw, case: usize, b: &Robot) -> String {
    let dim = b.motion.point_dim();
    let size = d.log_uniform(0.5, 2.0);
    let mass = b.mass * d.log_uniform(0.3, 3.0);
    let frame = b
        .cables
        .iter()
        .flat_map(|a| b.cables.iter().map(move |c| (a.frame - c.frame).norm()))
        .fold(0.0_f64, f64::max);
    let share = mass * 9.81 / b.cable_count() as f64;
    let max = share * d.log_uniform(4.0, 40.0);
    let min = max * d.log_uniform(0.01, 0.1);
    let mut y = String::new();
    writeln!(y, "name: random_{case}").unwrap();
    writeln!(y, "motion: {}", b.motion.name()).unwrap();
    writeln!(y, "gravity: {}", list((0..dim).map(|i| b.gravity[i]))).unwrap();
    let inertia = b.inertia * (mass / b.mass) * size * size;
    let inertia = match b.motion {
        Motion::Planar => format!("{:e}", inertia[(2, 2)]),
        Motion::Spatial => list((0..3).map(|i| inertia[(i, i)])),
    };
    writeln!(y, "platform: {{ mass: {mass:e}, inertia: {inertia} }}").unwrap();
    writeln!(y, "cables:").unwrap();
    for c in &b.cables {
        let a = (0..dim).map(|i| c.frame[i] * size + d.symmetric(0.05 * frame * size));
        let p = (0..dim).map(|i| c.platform[i] * size);
        writeln!(
            y,
            "  - {{ frame: {}, platform: {} }}",
            list(a),
            list(p.collect::<Vec<_>>())
        )
        .unwrap();
    }
    writeln!(y, "tension: {{ min: {min:e}, max: {max:e} }}").unwrap();
    let home = b
        .home
        .iter()
        .enumerate()
        .map(|(i, h)| if i < dim { h * size } else { *h });
    writeln!(y, "home: {}", list(home)).unwrap();
    y
}

/// The CASES descriptions, drawn in one sequence.
fn cases() -> Vec<String> {
    let bases: Vec<Robot> = BASES.iter().map(|n| base(n)).collect();
    let mut d = Draw(0x5eed_cab1e);
    (0..CASES)
        .map(|case| description(&mut d, case, &bases[case % bases.len()]))
        .collect()
}

// Two tests (even and odd cases) so that the halves run on two cores.
#[test]
fn accepted_means_stable_means_holds_home_even_cases() {
    accepted_means_stable_means_holds_home(0);
}

#[test]
fn accepted_means_stable_means_holds_home_odd_cases() {
    accepted_means_stable_means_holds_home(1);
}

fn accepted_means_stable_means_holds_home(parity: usize) {
    let mut accepted = 0;
    for yaml in cases().into_iter().skip(parity).step_by(2) {
        let Ok(checked) = cdpr_description::check_source("random.yaml", yaml.as_bytes()) else {
            continue;
        };
        accepted += 1;
        let r = checked.robot;
        let params = PlantParams::nominal(&r);
        // Judged stable at home and at every other pose `cdpr check` analyses.
        let margins = analyse(&r, &r, &params);
        assert_eq!(
            margins.len(),
            analysis_poses(&r).len(),
            "{yaml}\nnot linearised"
        );
        for m in &margins {
            assert!(m.stable(), "{yaml}\n{m:?}");
        }
        let e = hold_error(&r, 2.0);
        assert!(e < 1e-3, "{yaml}\ndrifts {e} m from home");
    }
    assert!(
        accepted >= CASES / 4,
        "only {accepted} of {} accepted",
        CASES / 2
    );
}
