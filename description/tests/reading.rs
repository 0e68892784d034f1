//! Every rule of reading a description — the bytes, the YAML, the schema
//! (unknown, missing, duplicate and mistyped fields, non-finite numbers) —
//! with the exact message it prints.
//!
//! Each case edits a valid description (robots/planar4.yaml or
//! robots/hrpcable.yaml) and lists every line `cdpr check` must report.

mod common;

use common::*;

#[test]
fn bundled_descriptions_are_valid() {
    let mut count = 0;
    for entry in std::fs::read_dir(root().join("robots")).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        if name.ends_with(".yaml") {
            expect(bundled(&name), &[]);
            count += 1;
        }
    }
    assert!(count >= 4, "robots/ holds {count} descriptions");
}

#[test]
fn bytes_that_are_not_utf8() {
    expect(b"name: ok\nmotion: \xff\xfe\n", &[
            "robot.yaml:2:9: error: the file is not UTF-8 text (invalid byte at offset 17); expected a YAML robot description in UTF-8",
        ]);
}

#[test]
fn empty_file() {
    expect(b"", &[
            "robot.yaml:1:1: error: the file is empty (no YAML document); expected a mapping with name, motion, gravity, platform, cables, tension and home (and optionally mpc, drives, tension_loop, forward_kinematics, plant, generator)",
        ]);
    expect(b"# only a comment\n", &[
            "robot.yaml:1:1: error: the file is empty (no YAML document); expected a mapping with name, motion, gravity, platform, cables, tension and home (and optionally mpc, drives, tension_loop, forward_kinematics, plant, generator)",
        ]);
}

#[test]
fn malformed_yaml() {
    expect("name: [unclosed\nmotion: planar\n", &[
            "robot.yaml:2:7: error: invalid YAML: illegal placement of ':' indicator; expected YAML: `key: value` lines, indented mappings, `[a, b]` lists and `- item` lists",
        ]);
}

#[test]
fn description_that_is_not_a_mapping() {
    expect("- just\n- a list\n", &[
            "robot.yaml:1:1: error: the description is a list of 2, not a mapping; expected a mapping with name, motion, gravity, platform, cables, tension and home (and optionally mpc, drives, tension_loop, forward_kinematics, plant, generator)",
        ]);
}

#[test]
fn aliases_and_second_documents() {
    expect(
        planar(&[
            ("mass: 5.0", "mass: &m 5.0"),
            ("inertia: 0.075", "inertia: *m"),
        ]),
        &[
            "robot.yaml:10:12: error: YAML aliases (*name) are not supported; expected the value written out",
        ],
    );
    expect(
        planar(&[]) + "---\nname: again\n",
        &["robot.yaml:35:1: error: a second YAML document begins here; expected one document per description"],
    );
}

#[test]
fn unknown_fields_with_suggestions() {
    expect(
        planar(&[
            ("  mass: 5.0", "  masss: 5.0"),
            ("name: planar4", "name: planar4\ncolour: red"),
        ]),
        &[
            "robot.yaml:5:1: error: unknown field `colour` at the top level; expected one of name, motion, gravity, platform, cables, tension, home, mpc, drives, tension_loop, forward_kinematics, plant, generator",
            "robot.yaml:9:3: error: unknown field `masss` in `platform` (did you mean `mass`?); expected one of mass, center_of_mass, inertia",
            "robot.yaml:9:3: error: missing field `mass` in `platform`; expected the platform mass in kg, a number > 0",
        ],
    );
}

#[test]
fn missing_fields() {
    expect(
        planar(&[
            ("  mass: 5.0\n", ""),
            ("tension: { min: 10.0, max: 200.0 }\n", ""),
        ]),
        &[
            "robot.yaml:4:1: error: missing field `tension` at the top level; expected a mapping {min: N, max: N}",
            "robot.yaml:8:3: error: missing field `mass` in `platform`; expected the platform mass in kg, a number > 0",
        ],
    );
}

#[test]
fn duplicate_fields() {
    expect(
        planar(&[("  mass: 5.0", "  mass: 5.0\n  mass: 6.0")]),
        &["robot.yaml:9:3: error: duplicate field `mass` in `platform`; expected each field once"],
    );
}

#[test]
fn wrong_types() {
    expect(
        planar(&[
            ("mass: 5.0", "mass: heavy"),
            ("gravity: [0, -9.81]", "gravity: down"),
            ("dt: 0.01", "dt: \"0.01\""),
            ("cables:\n", "cables:\n  - 3\n"),
        ]),
        &[
            "robot.yaml:6:10: error: `gravity` is `down`, not a list of numbers; expected [gx, gy, gz] in m/s² ([gx, gy] for planar motion)",
            "robot.yaml:8:9: error: `platform.mass` is `heavy`, not a number; expected the platform mass in kg, a number > 0",
            "robot.yaml:12:5: error: `cables[0]` is `3`, not a mapping; expected a mapping {frame: [..], platform: [..]}",
            "robot.yaml:20:7: error: `mpc.dt` is the string \"0.01\", not a number; expected the MPC sampling time in s, a number > 0 (default 0.01)",
        ],
    );
}

#[test]
fn numbers_that_are_not_finite() {
    expect(
        planar(&[
            ("mass: 5.0", "mass: .nan"),
            ("gravity: [0, -9.81]", "gravity: [0, -.inf]"),
            ("dt: 0.01", "dt: .inf"),
        ]),
        &[
            "robot.yaml:6:14: error: `gravity[1]` is `-.inf`, not a finite number; expected [gx, gy, gz] in m/s² ([gx, gy] for planar motion)",
            "robot.yaml:8:9: error: `platform.mass` is `.nan`, not a finite number; expected the platform mass in kg, a number > 0",
            "robot.yaml:19:7: error: `mpc.dt` is `.inf`, not a finite number; expected the MPC sampling time in s, a number > 0 (default 0.01)",
        ],
    );
}
