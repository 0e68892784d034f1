//! `--plot DIR`: the pictures of a run, as the paper's Figs. 3, 5 and 6 show
//! them (SVG, plotters): desired and actual pose per axis, the translation
//! and orientation errors, and each cable's commanded and measured tension
//! with the limits drawn.

use cdpr_reference::robot::{Motion, Robot};
use cdpr_simulator::closed_loop::Sample;
use plotters::prelude::*;
use std::path::Path;

type Failure = Box<dyn std::error::Error>;

fn range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let pad = ((hi - lo) * 0.05).max(1e-6);
    (lo - pad)..(hi + pad)
}

/// What the pictures of one run share: its samples, its robot, its title,
/// its length and how a pose coordinate is shown (m, or degrees for an angle).
struct Run<'a> {
    samples: &'a [Sample],
    robot: &'a Robot,
    title: &'a str,
    t_end: f64,
    /// Translation coordinates in a pose: 3 spatial, 2 planar.
    translation: usize,
}

impl Run<'_> {
    fn scale(&self, axis: usize, v: f64) -> f64 {
        if axis < self.translation {
            v
        } else {
            v.to_degrees()
        }
    }
}

/// Write `pose.svg`, `errors.svg` and `tensions.svg` into `dir`.
pub fn write_plots(
    dir: &Path,
    samples: &[Sample],
    robot: &Robot,
    title: &str,
) -> Result<(), Failure> {
    std::fs::create_dir_all(dir)?;
    let run = Run {
        samples,
        robot,
        title,
        t_end: samples.last().map_or(1.0, |s| s.time).max(1e-3),
        translation: if robot.motion == Motion::Spatial {
            3
        } else {
            2
        },
    };
    pose_plot(&dir.join("pose.svg"), &run)?;
    error_plot(&dir.join("errors.svg"), &run)?;
    tension_plot(&dir.join("tensions.svg"), &run)
}

/// Desired and actual pose, one panel per axis.
fn pose_plot(path: &Path, run: &Run) -> Result<(), Failure> {
    let Run {
        samples,
        robot,
        title,
        t_end,
        ..
    } = *run;
    let n = robot.dof();
    let axes: &[&str] = match robot.motion {
        Motion::Spatial => &[
            "x (m)",
            "y (m)",
            "z (m)",
            "roll (deg)",
            "pitch (deg)",
            "yaw (deg)",
        ],
        Motion::Planar => &["x (m)", "y (m)", "angle (deg)"],
    };
    let scale = |axis: usize, v: f64| run.scale(axis, v);
    let root = SVGBackend::new(path, (1000, 200 * n as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((n, 1));
    for (axis, panel) in panels.iter().enumerate() {
        let y = range(
            samples
                .iter()
                .flat_map(|s| [scale(axis, s.desired[axis]), scale(axis, s.actual[axis])]),
        );
        let mut chart = ChartBuilder::on(panel)
            .caption(
                if axis == 0 {
                    format!("{title}: desired (blue) and actual (red) pose")
                } else {
                    String::new()
                },
                ("sans-serif", 16),
            )
            .margin(8)
            .x_label_area_size(25)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..t_end, y)?;
        chart
            .configure_mesh()
            .y_desc(axes[axis])
            .x_desc("t (s)")
            .draw()?;
        chart.draw_series(LineSeries::new(
            samples
                .iter()
                .map(|s| (s.time, scale(axis, s.desired[axis]))),
            &BLUE,
        ))?;
        chart.draw_series(LineSeries::new(
            samples
                .iter()
                .map(|s| (s.time, scale(axis, s.actual[axis]))),
            &RED,
        ))?;
    }
    root.present()?;

    Ok(())
}

/// The translation error (mm) and the largest orientation error (degrees).
fn error_plot(path: &Path, run: &Run) -> Result<(), Failure> {
    let Run {
        samples,
        robot,
        title,
        t_end,
        translation,
    } = *run;
    let n = robot.dof();
    let root = SVGBackend::new(path, (1000, 500)).into_drawing_area();
    root.fill(&WHITE)?;
    let halves = root.split_evenly((2, 1));
    let translation_mm: Vec<(f64, f64)> = samples
        .iter()
        .map(|s| {
            (
                s.time,
                (&s.actual - &s.desired).rows(0, translation).norm() * 1e3,
            )
        })
        .collect();
    let orientation_deg: Vec<(f64, f64)> = samples
        .iter()
        .map(|s| {
            (
                s.time,
                (&s.actual - &s.desired)
                    .rows(translation, n - translation)
                    .amax()
                    .to_degrees(),
            )
        })
        .collect();
    for (panel, (data, label)) in halves.iter().zip([
        (translation_mm, "translation error (mm)"),
        (orientation_deg, "orientation error (deg)"),
    ]) {
        let y = range(data.iter().map(|p| p.1).chain([0.0]));
        let mut chart = ChartBuilder::on(panel)
            .caption(format!("{title}: {label}"), ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(25)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..t_end, y)?;
        chart
            .configure_mesh()
            .y_desc(label)
            .x_desc("t (s)")
            .draw()?;
        chart.draw_series(LineSeries::new(data, &RED))?;
    }
    root.present()?;

    Ok(())
}

/// Commanded (solid) and measured (light) tensions, limits dashed, one
/// panel per cable.
fn tension_plot(path: &Path, run: &Run) -> Result<(), Failure> {
    let Run {
        samples,
        robot,
        t_end,
        ..
    } = *run;
    let m = robot.cable_count();
    let rows = m.div_ceil(2);
    let root = SVGBackend::new(path, (1200, 180 * rows as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((rows, 2));
    let y = range(
        samples
            .iter()
            .flat_map(|s| {
                s.step
                    .tension_setpoints
                    .iter()
                    .chain(s.measured_tensions.iter())
                    .copied()
            })
            .chain([robot.tension_min, robot.tension_max]),
    );
    for (i, panel) in panels.iter().enumerate().take(m) {
        let mut chart = ChartBuilder::on(panel)
            .caption(
                format!("cable {}: τ_d (blue), measured (grey), limits (red)", i + 1),
                ("sans-serif", 14),
            )
            .margin(6)
            .x_label_area_size(22)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..t_end, y.clone())?;
        chart.configure_mesh().y_desc("N").draw()?;
        chart.draw_series(LineSeries::new(
            samples.iter().map(|s| (s.time, s.measured_tensions[i])),
            &RGBColor(160, 160, 160),
        ))?;
        chart.draw_series(LineSeries::new(
            samples
                .iter()
                .map(|s| (s.time, s.step.tension_setpoints[i])),
            &BLUE,
        ))?;
        for limit in [robot.tension_min, robot.tension_max] {
            chart.draw_series(DashedLineSeries::new(
                [(0.0, limit), (t_end, limit)],
                6,
                4,
                RED.into(),
            ))?;
        }
    }
    root.present()?;
    Ok(())
}
