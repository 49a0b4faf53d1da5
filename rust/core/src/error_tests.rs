//! Unit tests of `error.rs`.

use super::*;

#[test]
fn message_names_context_parameter_and_value() {
    let e = CoreError::invalid("Encoder", "pulses_per_rev", "an integer >= 1", 0);
    assert_eq!(
        e.to_string(),
        "Encoder: pulses_per_rev must be an integer >= 1, got 0"
    );
    assert!(e.is_invalid_input());
}

#[test]
fn positive_finite_rejects_zero_nan_inf() {
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(require_positive_finite("f", "period", bad).is_err());
    }
    assert_eq!(require_positive_finite("f", "period", 1e-3), Ok(1e-3));
    assert!(require_finite("f", "x", f64::NEG_INFINITY).is_err());
    assert_eq!(require_nonnegative("f", "x", 0.0), Ok(0.0));
    assert!(require_nonnegative("f", "x", -1e-300).is_err());
    assert!(require_in_half_open("f", "x", 1.0, 0.0, 1.0).is_err());
    assert!(require_in_open("f", "x", 0.0, 0.0, 1.0).is_err());
    assert_eq!(require_int_in("f", "n", 3, 1, 3), Ok(3));
    assert!(require_int_in("f", "n", 4, 1, 3).is_err());
    assert_eq!(require_int_at_least("f", "n", 1, 1), Ok(1));
    assert!(require_int_at_least("f", "n", 0, 1).is_err());
}

#[test]
fn added_helpers_accept_and_refuse_their_ranges() {
    assert_eq!(require_in_closed("f", "t", 1e-16, 1e-16, 1e-6), Ok(1e-16));
    assert_eq!(require_in_closed("f", "t", 1e-6, 1e-16, 1e-6), Ok(1e-6));
    for bad in [0.0, 1e-17, 2e-6, f64::NAN, f64::INFINITY] {
        assert!(
            require_in_closed("f", "t", bad, 1e-16, 1e-6).is_err(),
            "{bad}"
        );
    }
    assert_eq!(
        require_in_closed("Plant", "tolerance", 0.0, 1e-16, 1e-6)
            .unwrap_err()
            .to_string(),
        "Plant: tolerance must be in [1e-16, 1e-6], got 0.0"
    );
    assert_eq!(require_in_open_closed("f", "r", 2.0, 0.0, 2.0), Ok(2.0));
    for bad in [0.0, 2.5, -0.1, f64::NAN, f64::INFINITY] {
        assert!(
            require_in_open_closed("f", "r", bad, 0.0, 2.0).is_err(),
            "{bad}"
        );
    }
    assert_eq!(
        require_in_open_closed("BackwardDifference", "rel_accuracy", 0.0, 0.0, 2.0)
            .unwrap_err()
            .to_string(),
        "BackwardDifference: rel_accuracy must be in (0, 2], got 0.0"
    );

    assert_eq!(require_positive_or_none("f", "l", None), Ok(None));
    assert_eq!(
        require_positive_or_none("f", "l", Some(f64::INFINITY)),
        Ok(Some(f64::INFINITY))
    );
    for bad in [0.0, -1.0, f64::NAN, f64::NEG_INFINITY] {
        assert!(
            require_positive_or_none("f", "l", Some(bad)).is_err(),
            "{bad}"
        );
    }
    assert_eq!(
        require_positive_or_none("PDController", "torque_limit", Some(-2.0))
            .unwrap_err()
            .to_string(),
        "PDController: torque_limit must be None or a number > 0 (inf allowed), got -2.0"
    );

    assert_eq!(require_all_finite("f", "x", &[]), Ok(()));
    assert_eq!(require_all_finite("f", "x", &[0.0, -1e300]), Ok(()));
    assert_eq!(
        require_all_finite("Plant.simulate", "torques", &[1.0, f64::INFINITY, f64::NAN])
            .unwrap_err()
            .to_string(),
        "Plant.simulate: torques must be finite everywhere, got inf at index 1"
    );
}

#[test]
fn format_errors_give_line_and_column() {
    let e = CoreError::Format {
        line: 4,
        column: Some("count".into()),
        message: "expected an integer, got '2.5'".into(),
    };
    assert_eq!(
        e.to_string(),
        "line 4, column 'count': expected an integer, got '2.5'"
    );
    assert!(e.is_invalid_input() && !e.is_wrong_type());
    assert_eq!(e.clone().at("plant"), e);
    let e = CoreError::Format {
        line: 1,
        column: None,
        message: "m".into(),
    };
    assert_eq!(e.to_string(), "line 1: m");
}

#[test]
fn quoted_escapes_like_python_repr() {
    assert_eq!(quoted("2.5"), "'2.5'");
    assert_eq!(quoted(""), "''");
    assert_eq!(quoted("it's"), "'it\\'s'");
    assert_eq!(quoted("a\\b\tc\r\n"), "'a\\\\b\\tc\\r\\n'");
    assert_eq!(
        quoted("\u{0}\u{a0}\u{feff}\u{2028}"),
        "'\\x00\\xa0\\ufeff\\u2028'"
    );
    assert_eq!(quoted("z\u{e4}hler \u{3bc}"), "'z\u{e4}hler \u{3bc}'");
    let long = "x".repeat(41);
    assert_eq!(quoted(&long), format!("'{}...'", "x".repeat(40)));
    assert_eq!(quoted(&long[..40]), format!("'{}'", "x".repeat(40)));
}

#[test]
fn one_of_names_the_choices() {
    assert_eq!(require_one_of("f", "fit", "best", &["end", "best"]), Ok(1));
    assert_eq!(
        require_one_of("Foaw", "fit", "bst", &["end", "best"])
            .unwrap_err()
            .to_string(),
        "Foaw: fit must be one of \"end\", \"best\", got \"bst\""
    );
}

#[test]
fn constructor_errors_become_field_paths() {
    let e = CoreError::invalid("FrictionParams", "coulomb", "a finite number >= 0", -1.0)
        .at("friction")
        .at("plant");
    assert_eq!(
        e.to_string(),
        "plant.friction.coulomb: must be a finite number >= 0, got -1"
    );
    let e = CoreError::invalid("SampledReference", "position", "finite everywhere", "nan")
        .at_renamed("reference", &[("position", "sampled_position")]);
    assert_eq!(
        e.to_string(),
        "reference.sampled_position: must be finite everywhere, got nan"
    );
    assert!(e.is_invalid_input() && !e.is_wrong_type());
}

#[test]
fn each_kind_maps_to_its_python_class() {
    // (error, is_invalid_input, is_wrong_type): ValueError for the four
    // input kinds, TypeError only for a schema type error; the others are
    // RuntimeError / KeyboardInterrupt / MemoryError in the binding.
    let schema = |wrong_type| CoreError::Schema {
        path: "plant".into(),
        message: "m".into(),
        wrong_type,
    };
    let table = [
        (CoreError::invalid("c", "n", "x", 1), true, false),
        (
            CoreError::InvalidField {
                path: "plant.inertia".into(),
                expected: "x".into(),
                got: "1".into(),
            },
            true,
            false,
        ),
        (schema(false), true, false),
        (schema(true), true, true),
        (
            CoreError::Format {
                line: 2,
                column: None,
                message: "m".into(),
            },
            true,
            false,
        ),
        (
            CoreError::Numerical {
                context: "c",
                message: "m".into(),
            },
            false,
            false,
        ),
        (
            CoreError::Interrupted {
                context: "c",
                done: 3,
            },
            false,
            false,
        ),
        (CoreError::out_of_memory::<u8>("c", 1), false, false),
    ];
    for (e, invalid, wrong_type) in table {
        assert_eq!(e.is_invalid_input(), invalid, "{e:?}");
        assert_eq!(e.is_wrong_type(), wrong_type, "{e:?}");
    }
}

#[test]
fn out_of_memory_counts_bytes() {
    // count items of size_of::<T>() bytes, in u128 so that no count
    // overflows: 3 x 8 = 24, and usize::MAX x 24 exactly.
    let bytes = |e| match e {
        CoreError::OutOfMemory { bytes, .. } => bytes,
        other => panic!("{other:?}"),
    };
    assert_eq!(bytes(CoreError::out_of_memory::<u64>("c", 3)), 24);
    assert_eq!(bytes(CoreError::out_of_memory::<[u64; 3]>("c", 5)), 120);
    assert_eq!(
        bytes(CoreError::out_of_memory::<[u64; 3]>("c", usize::MAX)),
        usize::MAX as u128 * 24
    );
}

#[test]
fn the_parts_of_an_error_are_its_own_fields() {
    let field = CoreError::invalid("Plant", "coulomb", "a finite number >= 0", Real(-1.0))
        .at("plant.friction");
    assert_eq!(field.path(), Some("plant.friction.coulomb"));
    assert_eq!(field.expected_got(), Some(("a finite number >= 0", "-1.0")));
    assert_eq!(field.reason(), "must be a finite number >= 0, got -1.0");
    assert_eq!(
        (field.run(), field.parameter(), field.cause()),
        (None, None, None)
    );
    assert_eq!(
        field.to_string(),
        format!("{}: {}", field.path().unwrap(), field.reason())
    );

    let param = CoreError::invalid("Encoder", "pulses_per_rev", "an integer >= 1", 0);
    assert_eq!(param.parameter(), Some(("Encoder", "pulses_per_rev")));
    assert_eq!(param.path(), None);
    assert_eq!(
        param.reason(),
        "pulses_per_rev must be an integer >= 1, got 0"
    );

    let schema = CoreError::Schema {
        path: "plant.mass".into(),
        message: "unknown field `mass`".into(),
        wrong_type: true,
    };
    assert_eq!(schema.path(), Some("plant.mass"));
    assert_eq!(schema.expected_got(), None);
    assert_eq!(schema.reason(), "unknown field `mass`");
}

#[test]
fn an_error_in_a_run_keeps_its_parts_and_says_which_run() {
    let inner = CoreError::Schema {
        path: "period".into(),
        message: "invalid type: string \"x\", expected f64".into(),
        wrong_type: true,
    };
    let e = inner.clone().in_run(3);
    assert_eq!(e.to_string(), format!("configs[3]: {inner}"));
    assert_eq!(e.run(), Some(3));
    assert_eq!(e.innermost(), &inner);
    assert_eq!(e.path(), Some("period"));
    assert!(e.is_wrong_type() && e.is_invalid_input());
    assert_eq!(e.reason(), inner.reason());
    let numerical = CoreError::Numerical {
        context: "run_batch",
        message: "x".into(),
    }
    .in_run(0);
    assert!(!numerical.is_invalid_input() && !numerical.is_wrong_type());
}

#[test]
fn a_divergence_adds_its_hint_and_tag() {
    let e = CoreError::Diverged {
        error: Box::new(CoreError::Numerical {
            context: "Simulation.step",
            message: "at t = 1 s: not finite".into(),
        }),
        cause: "period",
        hint: "likely cause: the period too long.".into(),
    };
    assert_eq!(
        e.to_string(),
        "Simulation.step: at t = 1 s: not finite; likely cause: the period too long."
    );
    assert_eq!(e.cause(), Some("period"));
    assert!(!e.is_invalid_input());
}
