//! `cdpr inspect`: the numbers at one pose, for checking with another tool.

use cdpr_reference::distribution::{
    holding_margin, holding_tensions, holding_wrench, nearest_tensions,
};
use cdpr_reference::kinematics::cable_geometry;
use cdpr_reference::prediction::holding_qp;
use cdpr_reference::qp::active_set::solve;
use cdpr_reference::robot::Robot;
use nalgebra::{DMatrix, DVector};
use serde_json::{json, Value};
use std::path::Path;
use std::process::ExitCode;

fn parse_pose(robot: &Robot, text: Option<&str>) -> Result<DVector<f64>, String> {
    let Some(text) = text else {
        return Ok(robot.home.clone());
    };
    let values: Result<Vec<f64>, _> = text.split(',').map(|s| s.trim().parse::<f64>()).collect();
    let names = if robot.dof() == 6 {
        "x,y,z,roll,pitch,yaw"
    } else {
        "x,y,angle"
    };
    match values {
        // Within the 10 km that a description's points may lie in (`cdpr_description::limits`).
        Ok(v) if v.len() == robot.dof() && v.iter().all(|x| x.is_finite() && x.abs() <= 1e4) => {
            Ok(DVector::from_vec(v))
        }
        _ => Err(format!(
            "error: --pose `{text}` is not a pose of this {} robot; expected {} finite numbers within ±1e4: {names} (m, rad)",
            robot.motion.name(),
            robot.dof()
        )),
    }
}

fn rows(m: &DMatrix<f64>) -> Value {
    Value::Array(
        (0..m.nrows())
            .map(|i| json!(m.row(i).iter().copied().collect::<Vec<f64>>()))
            .collect(),
    )
}

fn vector(v: &DVector<f64>) -> Value {
    json!(v.iter().copied().collect::<Vec<f64>>())
}

fn fmt_vec(v: &DVector<f64>) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:.6}")).collect();
    format!("[{}]", items.join(", "))
}

/// Print the inspection of `robot` at `pose`.
pub fn run(path: &Path, pose: Option<&str>, as_json: bool) -> ExitCode {
    let Some(checked) = crate::load(path) else {
        return ExitCode::FAILURE;
    };
    let robot = &checked.robot;
    let pose = match parse_pose(robot, pose) {
        Ok(p) => p,
        Err(message) => {
            errln!("{message}");
            return ExitCode::FAILURE;
        }
    };
    let geometry = cable_geometry(robot, &pose);
    let w = &geometry.wrench_matrix;
    let wrench = holding_wrench(robot, &pose);
    let distribution = holding_tensions(robot, &pose);
    let margin = holding_margin(robot, &pose);
    let previous = distribution
        .clone()
        .unwrap_or_else(|| nearest_tensions(w, &wrench, robot.tension_min, robot.tension_max));
    let Some(qp) = holding_qp(robot, &pose, &previous) else {
        errln!("error: the model is singular at this pose (pitch at ±90°)");
        return ExitCode::FAILURE;
    };
    let solution = solve(&qp, None, robot.mpc.qp_max_iterations);
    if as_json {
        let out = json!({
            "robot": robot.name,
            "pose": vector(&pose),
            "cable_lengths": vector(&geometry.lengths),
            "wrench_matrix": rows(w),
            "holding_wrench": vector(&wrench),
            "tension_distribution": distribution.as_ref().map(vector),
            "tension_margin": margin,
            "qp": {
                "form": "min 0.5 U'HU + d'U s.t. lower <= U <= upper",
                "previous_tension": vector(&previous),
                "hessian": rows(&qp.hessian),
                "gradient": vector(&qp.gradient),
                "lower": vector(&qp.lower),
                "upper": vector(&qp.upper),
                "solution": vector(&solution.x),
                "iterations": solution.iterations,
                "status": format!("{:?}", solution.status),
                "kkt_residual": qp.kkt_residual(&solution.x),
            }
        });
        outln!("{out}");
    } else {
        outln!("{} at pose {}", robot.name, fmt_vec(&pose));
        outln!("cable lengths (m)      {}", fmt_vec(&geometry.lengths));
        outln!("wrench matrix W ({} x {}):", w.nrows(), w.ncols());
        for i in 0..w.nrows() {
            outln!("  {}", fmt_vec(&w.row(i).transpose()));
        }
        outln!("holding wrench -g (N, N m) {}", fmt_vec(&wrench));
        match (&distribution, margin) {
            (Some(t), Some(m)) => {
                outln!("tension distribution (N) {}  margin {m:.3} N", fmt_vec(t))
            }
            (_, Some(m)) => outln!(
                "tension distribution: none inside the limits (misses them by {:.3} N)",
                -m
            ),
            _ => outln!("tension distribution: none (W τ = -g has no solution)"),
        }
        outln!(
            "qp: {} variables, min ½UᵀHU + dᵀU s.t. {} <= U <= {}",
            qp.size(),
            robot.tension_min,
            robot.tension_max
        );
        outln!(
            "  solution (first step) {}",
            fmt_vec(&solution.x.rows(0, robot.cable_count()).into_owned())
        );
        outln!(
            "  {:?} after {} iterations, KKT residual {:.2e}; --json prints H and d",
            solution.status,
            solution.iterations,
            qp.kkt_residual(&solution.x)
        );
    }
    ExitCode::SUCCESS
}
