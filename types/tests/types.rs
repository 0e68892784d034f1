//! The shared types' behaviour.

use cdpr_types::{StepStatus, TensionLimitsError};

#[test]
fn every_status_code_round_trips_and_no_other_byte_is_a_status() {
    for (i, status) in StepStatus::ALL.iter().enumerate() {
        assert_eq!(usize::from(status.code()), i, "{status:?}");
        assert_eq!(StepStatus::from_code(status.code()), Some(*status));
    }
    for code in StepStatus::ALL.len()..=usize::from(u8::MAX) {
        assert_eq!(StepStatus::from_code(code as u8), None, "{code}");
    }
}

/// A code never changes meaning: logs written by one version read in the next.
#[test]
fn the_status_codes_are_the_published_ones() {
    let published = [
        (StepStatus::Ok, 0),
        (StepStatus::QpIterationLimit, 1),
        (StepStatus::QpNumericalFailure, 2),
        (StepStatus::ForwardKinematicsFailed, 3),
        (StepStatus::NonFiniteInput, 4),
        (StepStatus::ModelSingular, 5),
        (StepStatus::InputOutOfRange, 6),
    ];
    assert_eq!(published.len(), StepStatus::ALL.len());
    for (status, code) in published {
        assert_eq!(status.code(), code, "{status:?}");
    }
}

#[test]
fn only_the_applied_statuses_are_not_faults() {
    let applied: Vec<_> = StepStatus::ALL
        .into_iter()
        .filter(|s| !s.is_fault())
        .collect();
    assert_eq!(applied, [StepStatus::Ok, StepStatus::QpIterationLimit]);
}

#[test]
fn tension_limit_errors_say_what_was_wrong() {
    assert_eq!(
        TensionLimitsError::CannotHold.to_string(),
        "no tensions inside these limits hold the platform at its last pose"
    );
    let error: &dyn std::error::Error = &TensionLimitsError::Empty;
    assert_eq!(
        error.to_string(),
        "the lower tension limit is not below the upper one"
    );
}
