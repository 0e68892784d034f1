//! Trajectory files for `cdpr simulate --trajectory`: waypoints joined by
//! quintic segments, and plant-only payload events, read with the same
//! located diagnostics as robot descriptions:
//!
//! ```yaml
//! start: [x, y, z, a, b, c]      # n values
//! segments:
//!   - to: [x, y, z, a, b, c]
//!     duration: 4.0              # s, > 0
//!     dwell: 1.0                 # s, >= 0, optional
//! payload:                       # optional
//!   - at: 6.0                    # s, >= 0
//!     mass: 11.5                 # kg added (negative removes)
//!     ramp: 0.2                  # s over which it comes on (optional, default 0)
//! ```

use super::{PayloadEvent, Segment, Trajectory};
use crate::diagnostics::{Diagnostics, Reporter};
use crate::schema::{Decoder, Field, Section, Spanned};
use crate::yaml::{self, Mark};
use nalgebra::DVector;

const TOP: &[Field] = &[
    Field {
        name: "start",
        required: true,
    },
    Field {
        name: "segments",
        required: true,
    },
    Field {
        name: "payload",
        required: false,
    },
];
const SEGMENT: &[Field] = &[
    Field {
        name: "to",
        required: true,
    },
    Field {
        name: "duration",
        required: true,
    },
    Field {
        name: "dwell",
        required: false,
    },
];
const EVENT: &[Field] = &[
    Field {
        name: "at",
        required: true,
    },
    Field {
        name: "mass",
        required: true,
    },
    Field {
        name: "ramp",
        required: false,
    },
];

fn help(path: &str) -> &'static str {
    let generic: String = path.chars().filter(|c| !c.is_ascii_digit()).collect();
    match generic.as_str() {
        "" => "a mapping with start, segments and optionally payload",
        "start" | "segments[].to" => {
            "a pose: n numbers (x, y, z, roll, pitch, yaw; planar: x, y, angle)"
        }
        "segments" => "a list of 1 to 1000 {to: [..], duration: s, dwell: s}",
        "segments[].duration" => "the segment's duration in s, a number > 0 and at most 1e5",
        "segments[].dwell" => {
            "the hold at the segment's end in s, a number from 0 (the default) to 1e5"
        }
        "payload" => "a list of at most 1000 {at: s, mass: kg, ramp: s}",
        "payload[].ramp" => {
            "the time over which the mass comes on in s, a number >= 0 (default 0: at once)"
        }
        "payload[].at" => "the event's time in s, a number from 0 to 1e5",
        "payload[].mass" => "the mass added in kg (negative removes), at most 1e5 either way",
        _ => "a field of a trajectory file",
    }
}

/// Longest segment, dwell or event time, s (about 28 hours).
pub const MAX_TIME: f64 = 1e5;
/// Largest payload mass, kg (the largest platform mass a description takes).
pub const MAX_PAYLOAD: f64 = 1e5;
/// Farthest coordinate of a pose, m (as for a description's points).
pub const MAX_COORDINATE: f64 = 1e4;

/// Most segments, and most payload events, in one file: the simulator looks
/// a sample up among the segments h_p + 1 times a period.
pub const MAX_SEGMENTS: usize = 1000;

/// What a trajectory must fit: the robot's n and how its run is counted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrajectoryLimits {
    /// n: the values of every pose.
    pub dof: usize,
    /// The controller's sampling time, s: the whole trajectory lasts at least one period.
    pub dt: f64,
    /// Most control periods a run of it may take.
    pub max_steps: usize,
}

/// Read a trajectory file and check it against `limits`; every problem is
/// located in the file.
pub fn parse_trajectory(
    file: &str,
    bytes: &[u8],
    limits: TrajectoryLimits,
) -> Result<Trajectory, Diagnostics> {
    let mut report = Reporter::new(file);
    let Some(root) = crate::read_tree(&mut report, bytes, "a YAML trajectory file", help(""))
    else {
        return Err(report.finish());
    };
    let mut segments_mark = root.mark;
    let mut dec = Decoder {
        report: &mut report,
        help,
    };
    let mut out = Trajectory {
        start: DVector::zeros(0),
        segments: vec![],
        payload: vec![],
    };
    if let Some(top) = dec.section(&root, "", TOP) {
        if let Some(n) = top.get("start") {
            out.start = DVector::from_vec(pose(&mut dec, n, "start", limits.dof));
        }
        if let Some(n) = top.get("segments") {
            segments_mark = n.mark;
        }
        out.segments = segments(&mut dec, &top, segments_mark, limits.dof);
        out.payload = payload_events(&mut dec, &top);
    }
    if report.count() == 0 {
        check_duration(&mut report, &out, &limits, segments_mark);
    }
    if report.count() > 0 {
        return Err(report.finish());
    }
    Ok(out)
}

/// A pose of n coordinates within reach of the origin (empty when wrong: reported).
fn pose(dec: &mut Decoder, node: &yaml::Node, path: &str, dof: usize) -> Vec<f64> {
    match dec.numbers(node, path) {
        Some(p) if p.value.len() == dof => {
            if let Some(i) = p.value.iter().position(|v| v.abs() > MAX_COORDINATE) {
                dec.wrong(
                    p.mark,
                    path,
                    format!(
                        "has {} at [{i}], farther than {MAX_COORDINATE} m (rad) from the origin",
                        p.value[i]
                    ),
                );
                return vec![];
            }
            p.value
        }
        Some(p) => {
            dec.wrong(
                p.mark,
                path,
                format!("has {} values, the robot has n = {dof}", p.value.len()),
            );
            vec![]
        }
        None => vec![],
    }
}

/// The number at `key` of `s` (path `{path}.{key}`), reported unless `ok` holds for it.
fn number_where(
    dec: &mut Decoder,
    s: &Section,
    path: &str,
    key: &str,
    ok: impl Fn(f64) -> bool,
) -> Option<Spanned<f64>> {
    let here = format!("{path}.{key}");
    let v = s.get(key).and_then(|n| dec.number(n, &here))?;
    if !ok(v.value) {
        dec.wrong(
            v.mark,
            &here,
            format!("is {}", crate::limits::number_text(v.value)),
        );
    }
    Some(v)
}

/// `segments`: at least one, at most [`MAX_SEGMENTS`], each a pose, a
/// duration and a dwell.
fn segments(dec: &mut Decoder, top: &Section, mark: Mark, dof: usize) -> Vec<Segment> {
    let Some(items) = top.get("segments").and_then(|n| dec.list(n, "segments")) else {
        return vec![];
    };
    if items.is_empty() {
        dec.wrong(top.mark, "segments", "is empty");
    } else if items.len() > MAX_SEGMENTS {
        dec.wrong(
            mark,
            "segments",
            format!("has {} segments, more than {MAX_SEGMENTS}", items.len()),
        );
    }
    let mut out = Vec::new();
    for (i, item) in items.iter().enumerate() {
        let path = format!("segments[{i}]");
        let Some(s) = dec.section(item, &path, SEGMENT) else {
            continue;
        };
        let to = s
            .get("to")
            .map(|n| pose(dec, n, &format!("{path}.to"), dof))
            .unwrap_or_default();
        let duration = number_where(dec, &s, &path, "duration", |d| d > 0.0 && d <= MAX_TIME);
        let dwell = number_where(dec, &s, &path, "dwell", |d| (0.0..=MAX_TIME).contains(&d));
        out.push(Segment {
            to: DVector::from_vec(to),
            duration: duration.map_or(0.0, |d| d.value),
            dwell: dwell.map_or(0.0, |d| d.value),
        });
    }
    out
}

/// `payload`: at most [`MAX_SEGMENTS`] events, each a time, a mass and a ramp.
fn payload_events(dec: &mut Decoder, top: &Section) -> Vec<PayloadEvent> {
    let Some(items) = top.get("payload").and_then(|n| dec.list(n, "payload")) else {
        return vec![];
    };
    if items.len() > MAX_SEGMENTS {
        let mark = top.get("payload").map_or(top.mark, |n| n.mark);
        dec.wrong(
            mark,
            "payload",
            format!("has {} events, more than {MAX_SEGMENTS}", items.len()),
        );
    }
    let mut out = Vec::new();
    for (i, item) in items.iter().enumerate() {
        let path = format!("payload[{i}]");
        let Some(s) = dec.section(item, &path, EVENT) else {
            continue;
        };
        let at_node = s
            .get("at")
            .and_then(|n| dec.number(n, &format!("{path}.at")));
        let mass = number_where(dec, &s, &path, "mass", |m| m.abs() <= MAX_PAYLOAD);
        let at = at_node.inspect(|a| {
            if !(a.value >= 0.0 && a.value <= MAX_TIME) {
                dec.wrong(
                    a.mark,
                    &format!("{path}.at"),
                    format!("is {}", crate::limits::number_text(a.value)),
                );
            }
        });
        let ramp = number_where(dec, &s, &path, "ramp", |r| (0.0..=MAX_TIME).contains(&r));
        if let (Some(a), Some(m)) = (at, mass) {
            out.push(PayloadEvent {
                at: a.value,
                mass: m.value,
                ramp: ramp.map_or(0.0, |r| r.value.max(0.0)),
            });
        }
    }
    out
}

/// The whole trajectory lasts at least one control period and at most what one run takes.
fn check_duration(report: &mut Reporter, out: &Trajectory, limits: &TrajectoryLimits, mark: Mark) {
    let total: f64 = out.segments.iter().map(|s| s.duration + s.dwell).sum();
    let periods = total / limits.dt;
    if !(periods >= 0.5) {
        report.error(
            mark,
            format!(
                "the trajectory lasts {total} s, shorter than one control period (mpc.dt = {} s)",
                limits.dt
            ),
            "expected segments lasting at least one control period in all",
        );
    } else if periods > limits.max_steps as f64 + 0.5 {
        report.error(
            mark,
            format!(
                "the trajectory lasts {total} s, {periods:.0} control periods of {} s",
                limits.dt
            ),
            format!(
                "expected at most {} control periods in one run (split the trajectory, or simulate fewer seconds)",
                limits.max_steps
            ),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PLANAR: TrajectoryLimits = TrajectoryLimits {
        dof: 3,
        dt: 0.01,
        max_steps: 200_000,
    };

    #[test]
    fn a_run_shorter_than_a_period_or_too_long_is_located() {
        let short = parse_trajectory(
            "t.yaml",
            b"start: [0, 0, 0]\nsegments:\n  - { to: [1, 0, 0], duration: 0.001 }\n",
            PLANAR,
        )
        .unwrap_err()
        .to_string();
        assert!(
            short.contains(
                "t.yaml:3:3: error: the trajectory lasts 0.001 s, shorter than one control period"
            ),
            "{short}"
        );
        let long = parse_trajectory(
            "t.yaml",
            b"start: [0, 0, 0]\nsegments:\n  - { to: [1, 0, 0], duration: 90000 }\n",
            PLANAR,
        )
        .unwrap_err()
        .to_string();
        assert!(long.contains("9000000 control periods"), "{long}");
        let many = format!(
            "start: [0, 0, 0]\nsegments:\n{}",
            "  - { to: [0, 0, 0], duration: 0.01 }\n".repeat(MAX_SEGMENTS + 1)
        );
        let many = parse_trajectory("t.yaml", many.as_bytes(), PLANAR)
            .unwrap_err()
            .to_string();
        assert!(
            many.contains("t.yaml:3:3: error: `segments` has 1001 segments, more than 1000"),
            "{many}"
        );
        let huge = parse_trajectory(
            "t.yaml",
            b"start: [0, 0, 0]\nsegments:\n  - { to: [1, 0, 0], duration: 1e12 }\n",
            PLANAR,
        )
        .unwrap_err()
        .to_string();
        assert!(
            huge.contains("t.yaml:3:32: error: `segments[0].duration` is 1e12"),
            "{huge}"
        );
    }

    #[test]
    fn reads_a_trajectory_and_locates_its_problems() {
        let ok = parse_trajectory(
            "t.yaml",
            b"start: [0, 0, 0]\nsegments:\n  - to: [1, 0, 0]\n    duration: 2\n    dwell: 1\npayload:\n  - { at: 1, mass: 2 }\n",
            PLANAR,
        )
        .unwrap();
        assert_eq!(
            ok.segments[0],
            Segment {
                to: DVector::from_vec(vec![1.0, 0.0, 0.0]),
                duration: 2.0,
                dwell: 1.0
            }
        );
        assert_eq!(
            ok.payload,
            vec![PayloadEvent {
                at: 1.0,
                mass: 2.0,
                ramp: 0.0
            }]
        );
        let err = parse_trajectory(
            "t.yaml",
            b"start: [0, 0]\nsegments:\n  - { to: [1, 0, 0], duration: 0, dwel: 1 }\n",
            PLANAR,
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("t.yaml:1:8: error: `start` has 2 values, the robot has n = 3"),
            "{err}"
        );
        assert!(
            err.contains(
                "t.yaml:3:35: error: unknown field `dwel` in `segments[0]` (did you mean `dwell`?)"
            ),
            "{err}"
        );
        assert!(err.contains("`segments[0].duration` is 0"), "{err}");
    }
}
