//! `cdpr workspace ROBOT [--plot DIR]`: the wrench-feasible workspace as
//! the experiments are sized from it ([`cdpr_simulator::workspace`]), and
//! SVG slices through home.

use cdpr_reference::robot::{Motion, Robot};
use cdpr_simulator::scenarios::{reduced_tension_max, sizing};
use cdpr_simulator::workspace::{slice, working_margin, Slice};
use plotters::prelude::*;
use std::path::Path;
use std::process::ExitCode;

fn name(robot: &Robot, k: usize) -> &'static str {
    robot.motion.pose_names().get(k).copied().unwrap_or("?")
}

/// Print the sizing; with `plot`, write one SVG per slice through home.
pub fn run(path: &Path, plot: Option<&Path>) -> ExitCode {
    let Some(checked) = crate::load(path) else {
        return ExitCode::FAILURE;
    };
    let robot = &checked.robot;
    let s = sizing(robot);
    outln!(
        "{}: wrench-feasible workspace, tensions in [{}, {}] N, working margin {:.1} N",
        crate::shown(path),
        robot.tension_min,
        robot.tension_max,
        working_margin(robot)
    );
    let axes = [
        s.axes.horizontal[0],
        s.axes.horizontal[1],
        Some(s.axes.vertical),
        Some(s.axes.rotation),
    ];
    for (axis, reach) in axes.iter().zip(s.reach) {
        if let Some(k) = axis {
            let unit = if k < &robot.motion.point_dim() {
                "m"
            } else {
                "rad"
            };
            outln!(
                "  reach     ±{reach:.3} {unit} along {} from home (the nearer side)",
                name(robot, *k)
            );
        }
    }
    outln!(
        "  pick-and-place  {} waypoints at {:.0} % of the template, peak acceleration {:.3} m/s²",
        s.waypoints.len(),
        100.0 * s.fraction,
        s.peak_acceleration
    );
    outln!(
        "  payload         {:.3} m of vertical travel carrying 50 % more mass",
        s.payload_drop
    );
    outln!(
        "  reduced limit   τ_max = {:.1} N for the reduced-limit run",
        reduced_tension_max(robot, &s)
    );
    let Some(dir) = plot else {
        return ExitCode::SUCCESS;
    };
    let pairs: Vec<(usize, usize)> = match robot.motion {
        Motion::Spatial => vec![(0, 1), (0, 2), (1, 2)],
        Motion::Planar => vec![(0, 1)],
    };
    for pair in pairs {
        let sl = slice(robot, pair, 60);
        let file = dir.join(format!(
            "workspace_{}{}.svg",
            name(robot, pair.0),
            name(robot, pair.1)
        ));
        if let Err(e) = draw(&file, robot, &sl) {
            errln!("error: cannot write {}: {e}", crate::shown(&file));
            return ExitCode::FAILURE;
        }
        outln!("  wrote     {}", crate::shown(&file));
    }
    ExitCode::SUCCESS
}

/// One slice: each cell coloured by its margin (grey where no tension holds it).
fn draw(file: &Path, robot: &Robot, s: &Slice) -> Result<(), Box<dyn std::error::Error>> {
    if let Some(parent) = file.parent() {
        std::fs::create_dir_all(parent)?;
    }
    let root = SVGBackend::new(file, (800, 700)).into_drawing_area();
    root.fill(&WHITE)?;
    let (u0, u1) = (s.u[0], *s.u.last().unwrap_or(&1.0));
    let (v0, v1) = (s.v[0], *s.v.last().unwrap_or(&1.0));
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "{}: tension margin through home ({} - {})",
                robot.name,
                name(robot, s.axes.0),
                name(robot, s.axes.1)
            ),
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(u0..u1, v0..v1)?;
    chart
        .configure_mesh()
        .x_desc(name(robot, s.axes.0))
        .y_desc(name(robot, s.axes.1))
        .draw()?;
    let half = 0.5 * (robot.tension_max - robot.tension_min);
    let du = (u1 - u0) / (s.u.len().max(2) - 1) as f64;
    let dv = (v1 - v0) / (s.v.len().max(2) - 1) as f64;
    let mut cells = Vec::new();
    for (a, &u) in s.u.iter().enumerate() {
        for (b, &v) in s.v.iter().enumerate() {
            let m = s.margin[a][b];
            let colour = if m >= 0.0 {
                let t = (m / half).clamp(0.0, 1.0);
                RGBColor(
                    (230.0 - 200.0 * t) as u8,
                    (240.0 - 80.0 * t) as u8,
                    (230.0 - 200.0 * t) as u8,
                )
            } else {
                RGBColor(215, 215, 215)
            };
            cells.push(Rectangle::new(
                [(u - 0.5 * du, v - 0.5 * dv), (u + 0.5 * du, v + 0.5 * dv)],
                colour.filled(),
            ));
        }
    }
    chart.draw_series(cells)?;
    let home = (robot.home[s.axes.0], robot.home[s.axes.1]);
    chart.draw_series(std::iter::once(Circle::new(home, 5, BLACK.filled())))?;
    root.present()?;
    Ok(())
}
