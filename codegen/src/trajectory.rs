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

use crate::diagnostics::{Diagnostics, Reporter};
use crate::schema::{Decoder, Field};
use crate::yaml::{self, Mark};

/// One segment as read.
#[derive(Clone, Debug, PartialEq)]
pub struct SegmentFile {
    /// Target pose.
    pub to: Vec<f64>,
    /// s.
    pub duration: f64,
    /// s.
    pub dwell: f64,
}

/// A payload event as read.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PayloadFile {
    /// When it starts, s.
    pub at: f64,
    /// Mass added, kg (negative removes).
    pub mass: f64,
    /// Over how long the mass comes on (a sling taking up the load), s; 0: at once.
    pub ramp: f64,
}

/// A trajectory file as read (poses not yet checked against a robot's n).
#[derive(Clone, Debug, PartialEq)]
pub struct TrajectoryFile {
    /// Starting pose.
    pub start: Vec<f64>,
    /// Segments.
    pub segments: Vec<SegmentFile>,
    /// Payload events.
    pub payload: Vec<PayloadFile>,
}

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
        "segments" => "a list of {to: [..], duration: s, dwell: s}",
        "segments[].duration" => "the segment's duration in s, a number > 0",
        "segments[].dwell" => "the hold at the segment's end in s, a number >= 0 (default 0)",
        "payload" => "a list of {at: s, mass: kg, ramp: s}",
        "payload[].ramp" => {
            "the time over which the mass comes on in s, a number >= 0 (default 0: at once)"
        }
        "payload[].at" => "the event's time in s, a number >= 0",
        "payload[].mass" => "the mass added in kg (negative removes)",
        _ => "a field of a trajectory file",
    }
}

/// Read a trajectory file; `dof` is the robot's n, which every pose must have.
pub fn parse_trajectory(
    file: &str,
    bytes: &[u8],
    dof: usize,
) -> Result<TrajectoryFile, Diagnostics> {
    let mut report = Reporter::new(file);
    let Ok(text) = std::str::from_utf8(bytes) else {
        report.error(
            Mark { line: 1, col: 1 },
            "the file is not UTF-8 text",
            "expected a YAML trajectory file",
        );
        return Err(report.finish());
    };
    let root = match yaml::parse(text) {
        Ok(Some(root)) => root,
        Ok(None) => {
            report.error(
                Mark { line: 1, col: 1 },
                "the file is empty",
                format!("expected {}", help("")),
            );
            return Err(report.finish());
        }
        Err(e) => {
            report.error(e.mark, e.message, e.help);
            return Err(report.finish());
        }
    };
    let mut dec = Decoder {
        report: &mut report,
        help,
    };
    let mut out = TrajectoryFile {
        start: vec![],
        segments: vec![],
        payload: vec![],
    };
    if let Some(top) = dec.section(&root, "", TOP) {
        let pose = |dec: &mut Decoder, node: &yaml::Node, path: &str| -> Vec<f64> {
            match dec.numbers(node, path) {
                Some(p) if p.value.len() == dof => p.value,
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
        };
        if let Some(n) = top.get("start") {
            out.start = pose(&mut dec, n, "start");
        }
        if let Some(items) = top.get("segments").and_then(|n| dec.list(n, "segments")) {
            if items.is_empty() {
                dec.wrong(top.mark, "segments", "is empty");
            }
            for (i, item) in items.iter().enumerate() {
                let path = format!("segments[{i}]");
                let Some(s) = dec.section(item, &path, SEGMENT) else {
                    continue;
                };
                let to = s
                    .get("to")
                    .map(|n| pose(&mut dec, n, &format!("{path}.to")))
                    .unwrap_or_default();
                let duration = s
                    .get("duration")
                    .and_then(|n| dec.number(n, &format!("{path}.duration")));
                let dwell = s
                    .get("dwell")
                    .and_then(|n| dec.number(n, &format!("{path}.dwell")));
                if let Some(d) = &duration {
                    if !(d.value > 0.0) {
                        dec.wrong(
                            d.mark,
                            &format!("{path}.duration"),
                            format!("is {}", d.value),
                        );
                    }
                }
                if let Some(d) = &dwell {
                    if d.value < 0.0 {
                        dec.wrong(d.mark, &format!("{path}.dwell"), format!("is {}", d.value));
                    }
                }
                out.segments.push(SegmentFile {
                    to,
                    duration: duration.map_or(0.0, |d| d.value),
                    dwell: dwell.map_or(0.0, |d| d.value),
                });
            }
        }
        if let Some(items) = top.get("payload").and_then(|n| dec.list(n, "payload")) {
            for (i, item) in items.iter().enumerate() {
                let path = format!("payload[{i}]");
                let Some(s) = dec.section(item, &path, EVENT) else {
                    continue;
                };
                let at = s
                    .get("at")
                    .and_then(|n| dec.number(n, &format!("{path}.at")));
                let mass = s
                    .get("mass")
                    .and_then(|n| dec.number(n, &format!("{path}.mass")));
                if let Some(a) = &at {
                    if a.value < 0.0 {
                        dec.wrong(a.mark, &format!("{path}.at"), format!("is {}", a.value));
                    }
                }
                let ramp = s
                    .get("ramp")
                    .and_then(|n| dec.number(n, &format!("{path}.ramp")));
                if let Some(r) = &ramp {
                    if r.value < 0.0 {
                        dec.wrong(r.mark, &format!("{path}.ramp"), format!("is {}", r.value));
                    }
                }
                if let (Some(a), Some(m)) = (at, mass) {
                    out.payload.push(PayloadFile {
                        at: a.value,
                        mass: m.value,
                        ramp: ramp.map_or(0.0, |r| r.value.max(0.0)),
                    });
                }
            }
        }
    }
    if report.count() > 0 {
        return Err(report.finish());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_a_trajectory_and_locates_its_problems() {
        let ok = parse_trajectory(
            "t.yaml",
            b"start: [0, 0, 0]\nsegments:\n  - to: [1, 0, 0]\n    duration: 2\n    dwell: 1\npayload:\n  - { at: 1, mass: 2 }\n",
            3,
        )
        .unwrap();
        assert_eq!(
            ok.segments[0],
            SegmentFile {
                to: vec![1.0, 0.0, 0.0],
                duration: 2.0,
                dwell: 1.0
            }
        );
        assert_eq!(
            ok.payload,
            vec![PayloadFile {
                at: 1.0,
                mass: 2.0,
                ramp: 0.0
            }]
        );
        let err = parse_trajectory(
            "t.yaml",
            b"start: [0, 0]\nsegments:\n  - { to: [1, 0, 0], duration: 0, dwel: 1 }\n",
            3,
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
