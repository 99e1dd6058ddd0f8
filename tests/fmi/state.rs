//! FMU states (§2.1.8): get, set, free, serialize, deserialize; restored runs continue bit-identically; damaged or foreign bytes are refused.

use super::support::*;
use proptest::prelude::*;
use std::ptr::null_mut;
use tankslosh::fmi::exports::*;
use tankslosh::fmi::snapshot::HEADER_LENGTH;
use tankslosh::fmi::types::{FmuStatePointer, Status};
use tankslosh::fmi::variables::Causality;

#[test]
fn uninitialized_state_round_trips_into_a_fresh_instance() {
    let source = Fmu::new("source");
    assert_eq!(source.set_real("fill.height", 1.1), Status::Ok);
    assert_eq!(source.set_real("tank.y", 0.05), Status::Ok);
    assert_eq!(source.setup(0.5, Some(3.0)), Status::Ok);
    assert_eq!(source.enter(), Status::Ok);
    let bytes = source.serialize_state();
    assert_eq!(&bytes[..8], b"TSLOSHST");
    let fresh = Fmu::new("fresh");
    assert_eq!(
        fresh.restore_serialized(&bytes),
        (Status::Ok, Status::Ok),
        "{:?}",
        fresh.messages()
    );
    // restored: initialization mode, values
    assert_eq!(fresh.real("fill.height"), 1.1);
    assert_eq!(fresh.real("tank.y"), 0.05);
    assert_eq!(fresh.enter(), Status::Error, "already in initialization mode");
    // the serialized form is deterministic
    assert_eq!(source.serialize_state(), bytes);
    // the fresh instance kept its own experiment (no stop time): only that differs
    let again = fresh.serialize_state();
    assert_ne!(again, bytes);
    let text = String::from_utf8_lossy(&again[HEADER_LENGTH..]).into_owned();
    assert!(text.contains("\"stop_time\":null"), "{text}");
}

#[test]
fn get_fmu_state_reuses_and_set_fmu_state_restores_in_place() {
    let fmu = Fmu::new("inplace");
    let mut state: FmuStatePointer = null_mut();
    assert_eq!(fmu.set_real("tank.x", 1.0), Status::Ok);
    assert_eq!(unsafe { fmi2GetFMUstate(fmu.c, &mut state) }, Status::Ok);
    let first = state;
    assert_eq!(fmu.set_real("tank.x", 2.0), Status::Ok);
    assert_eq!(unsafe { fmi2GetFMUstate(fmu.c, &mut state) }, Status::Ok);
    assert_eq!(state, first, "a non-NULL *FMUstate is overwritten, not reallocated");
    assert_eq!(fmu.set_real("tank.x", 3.0), Status::Ok);
    assert_eq!(unsafe { fmi2SetFMUstate(fmu.c, state) }, Status::Ok);
    assert_eq!(fmu.enter(), Status::Ok);
    assert_eq!(fmu.real("tank.x"), 2.0);
    assert_eq!(unsafe { fmi2FreeFMUstate(fmu.c, &mut state) }, Status::Ok);
    assert!(state.is_null());
    assert_eq!(
        unsafe { fmi2FreeFMUstate(fmu.c, &mut state) },
        Status::Ok,
        "freeing NULL is a no-op"
    );
    assert_eq!(unsafe { fmi2SetFMUstate(fmu.c, null_mut()) }, Status::Error);
}

/// (needs the core) a state saved mid-run, serialized and restored — into the same instance
/// and into a fresh, merely instantiated one (fmpy's `simulate_fmu(fmu_state=...)`) —
/// continues bit-identically.
#[test]
fn state_round_trip_is_bit_identical() {
    let h = 0.01;
    let fmu = Fmu::initialized("original", Some(1.0));
    run_lateral(&fmu, 0.1, 0.0, h, 10);
    let bytes = fmu.serialize_state();
    let continued = run_lateral(&fmu, 0.1, 10.0 * h, h, 10);

    assert_eq!(fmu.restore_serialized(&bytes), (Status::Ok, Status::Ok), "{:?}", fmu.messages());
    assert_eq!(run_lateral(&fmu, 0.1, 10.0 * h, h, 10), continued, "same instance");

    let fresh = Fmu::new("fresh");
    assert_eq!(
        fresh.restore_serialized(&bytes),
        (Status::Ok, Status::Ok),
        "{:?}",
        fresh.messages()
    );
    assert_eq!(run_lateral(&fresh, 0.1, 10.0 * h, h, 10), continued, "fresh instance");
}

/// (needs the core) a run saved at its stop time continues in a fresh instance (fmpy's
/// `simulate_fmu(fmu_state=..., start_time=t_saved)` calls no fmi2SetupExperiment): the fresh
/// instance keeps its own (undefined) stop time; a rewind in the running instance keeps the
/// experiment's.
#[test]
fn state_saved_at_the_stop_time_continues_in_a_fresh_instance() {
    let h = 0.01;
    let first = Fmu::initialized("first-leg", Some(0.05));
    run_lateral(&first, 0.1, 0.0, h, 5);
    let bytes = first.serialize_state();
    assert_eq!(first.do_step(0.05, h), Status::Error, "past the first run's stopTime");
    let second = Fmu::new("second-leg");
    assert_eq!(
        second.restore_serialized(&bytes),
        (Status::Ok, Status::Ok),
        "{:?}",
        second.messages()
    );
    run_lateral(&second, 0.1, 0.05, h, 5);
    let mut last = f64::NAN;
    assert_eq!(unsafe { fmi2GetRealStatus(second.c, 2, &mut last) }, Status::Ok);
    assert!((last - 0.1).abs() < 1e-12, "continued to {last}");
}

/// (needs the core) The same through a serialized state (another process would do the same),
/// and fmi2Reset and fmi2Terminate from stepFailed.
#[test]
fn a_discarded_instance_restores_from_serialized_bytes_and_resets() {
    let h = 0.01;
    let fmu = Fmu::initialized_small("diverge-bytes", None);
    run_lateral(&fmu, 0.05, 0.0, h, 2);
    let bytes = fmu.serialize_state();
    let continued = {
        let copy = Fmu::new("copy");
        assert_eq!(copy.restore_serialized(&bytes), (Status::Ok, Status::Ok));
        run_lateral(&copy, 0.05, 2.0 * h, h, 2)
    };
    assert_eq!(fmu.set_real("tank.y", -HUGE_JUMP), Status::Ok);
    assert_eq!(fmu.do_step(2.0 * h, h), Status::Discard);
    fmu.assert_logged(&["discarded", "the liquid state became non-finite"]);
    assert_eq!(fmu.last_successful_time(), 2.0 * h);
    for v in real_variables(Causality::Output) {
        assert!(fmu.real(v.name).is_finite(), "{} after a non-finite failure", v.name);
    }
    assert_eq!(fmu.restore_serialized(&bytes), (Status::Ok, Status::Ok), "{:?}", fmu.messages());
    assert_eq!(
        run_lateral(&fmu, 0.05, 2.0 * h, h, 2),
        continued,
        "bit-identical after the restore"
    );
    // diverge again; terminate is allowed in stepFailed, reset brings it back
    assert_eq!(fmu.set_real("tank.y", JUMP), Status::Ok);
    assert_eq!(fmu.do_step(4.0 * h, h), Status::Discard);
    assert_eq!(unsafe { fmi2Terminate(fmu.c) }, Status::Ok);
    assert_eq!(fmu.reset(), Status::Ok);
    for (n, v) in SMALL_MESH {
        assert_eq!(fmu.set_integer(n, v), Status::Ok);
    }
    fmu.initialize(None);
    assert_eq!(fmu.do_step(0.0, h), Status::Ok);
}

#[test]
fn serialized_state_header_rejections() {
    let fmu = Fmu::new("reject");
    let bytes = fmu.serialize_state();
    assert!(bytes.len() > HEADER_LENGTH);
    let garbage: Vec<u8> = (0..200u32).map(|i| (i * 37 % 251) as u8).collect();
    assert_eq!(fmu.restore_serialized(&garbage).0, Status::Error);
    assert!(fmu.logged("bad magic"));
    assert_eq!(fmu.restore_serialized(&bytes[..bytes.len() / 2]).0, Status::Error);
    assert!(fmu.logged("truncated"));
    assert_eq!(fmu.restore_serialized(&bytes[..20]).0, Status::Error);
    assert!(fmu.logged("too few"));
    let mut flipped = bytes.clone();
    flipped[HEADER_LENGTH + 5] ^= 0x01;
    assert_eq!(fmu.restore_serialized(&flipped).0, Status::Error);
    assert!(fmu.logged("checksum"));
    let mut foreign = bytes.clone();
    foreign[13] = b'X';
    assert_eq!(fmu.restore_serialized(&foreign).0, Status::Error);
    assert!(fmu.logged("another FMU"));
    let mut version = bytes.clone();
    version[8] = 2;
    assert_eq!(fmu.restore_serialized(&version).0, Status::Error);
    assert!(fmu.logged("version 2"));
    assert_eq!(fmu.restore_serialized(&[]).0, Status::Error);
    // the size argument of fmi2SerializeFMUstate must be exact
    let mut state: FmuStatePointer = null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(fmu.c, &mut state) }, Status::Ok);
    let mut small = vec![0u8; 10];
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(fmu.c, state, small.as_mut_ptr().cast(), 10) },
        Status::Error
    );
    assert_eq!(unsafe { fmi2FreeFMUstate(fmu.c, &mut state) }, Status::Ok);
    // a valid state is still accepted after all that
    assert_eq!(fmu.restore_serialized(&bytes), (Status::Ok, Status::Ok));
}

/// The serialized bytes of an instance in initialization mode with a few values set.
fn sample_serialized_state() -> Vec<u8> {
    let fmu = Fmu::new("sample");
    assert_eq!(fmu.set_real("tank.y", 0.05), Status::Ok);
    assert_eq!(fmu.set_integer("mesh.nz", 3), Status::Ok);
    assert_eq!(fmu.setup(0.0, Some(4.0)), Status::Ok);
    assert_eq!(fmu.enter(), Status::Ok);
    fmu.serialize_state()
}

/// Checks that deserializing `bytes` never panics (a panic would be fmi2Fatal) and either is
/// refused or gives a state the instance accepts and can continue from.
fn check_mutated(bytes: &[u8]) -> Result<(), TestCaseError> {
    let fmu = Fmu::new("mutated");
    let (deserialized, set) = fmu.restore_serialized(bytes);
    prop_assert!(deserialized == Status::Ok || deserialized == Status::Error, "{deserialized:?}");
    if deserialized == Status::Ok {
        prop_assert!(set == Status::Ok || set == Status::Error, "{set:?}");
    }
    prop_assert_eq!(unsafe { fmi2Reset(fmu.c) }, Status::Ok, "the instance is still usable");
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, .. ProptestConfig::default() })]

    #[test]
    fn truncated_serialized_state_is_refused(cut in 0usize..2000) {
        let bytes = sample_serialized_state();
        let cut = cut % bytes.len();
        let fmu = Fmu::new("truncated");
        prop_assert_eq!(fmu.restore_serialized(&bytes[..cut]).0, Status::Error);
    }

    #[test]
    fn flipped_bytes_never_crash(flips in prop::collection::vec((any::<usize>(), 1u8..=255), 1..8)) {
        let mut bytes = sample_serialized_state();
        for (at, mask) in flips {
            let n = bytes.len();
            bytes[at % n] ^= mask;
        }
        check_mutated(&bytes)?;
    }

    #[test]
    fn random_garbage_never_crashes(garbage in prop::collection::vec(any::<u8>(), 0..600)) {
        check_mutated(&garbage)?;
        // garbage behind a valid header, too
        let bytes = sample_serialized_state();
        check_mutated(&reseal(&bytes, &garbage))?;
    }

    #[test]
    fn resealed_payload_mutations_never_crash(
        edits in prop::collection::vec((any::<usize>(), any::<u8>()), 1..6),
        cut in any::<usize>(),
    ) {
        let bytes = sample_serialized_state();
        let mut payload = bytes[HEADER_LENGTH..].to_vec();
        for (at, value) in edits {
            let n = payload.len();
            payload[at % n] = value;
        }
        check_mutated(&reseal(&bytes, &payload))?;
        let keep = cut % (payload.len() + 1);
        check_mutated(&reseal(&bytes, &payload[..keep]))?;
    }
}

/// (needs the core) Structurally wrong but well-formed states of a *running* instance (arrays
/// of the wrong length anywhere in the simulation state, the JSON resealed so that the
/// checksum passes): fmi2DeSerializeFMUstate or fmi2SetFMUstate refuse them with fmi2Error,
/// or, if accepted, the next fmi2DoStep works or fails cleanly. Never fmi2Fatal (a panic
/// caught in the core would be one). Regression test for the unchecked Jacobian anchor of a
/// deserialized state (a wrong length panicked in the next fmi2DoStep: fmi2Fatal).
#[test]
fn wrong_length_arrays_in_a_running_state_are_refused_not_fatal() {
    let fmu = Fmu::initialized_small("source", None);
    run_lateral(&fmu, 0.05, 0.0, 0.01, 2);
    let bytes = fmu.serialize_state();
    let payload = String::from_utf8(bytes[HEADER_LENGTH..].to_vec()).unwrap();
    // every JSON array of numbers: drop its first element, or empty it
    let mut edits = 0;
    let mut accepted = 0;
    let starts: Vec<usize> = payload.match_indices('[').map(|(i, _)| i).collect();
    for &at in &starts {
        let Some(len) = payload[at..].find(']') else { continue };
        let inner = &payload[at + 1..at + len];
        if inner.contains('[') || inner.contains('{') || inner.is_empty() {
            continue;
        }
        let without_first = match inner.find(',') {
            Some(comma) => {
                format!("{}[{}{}", &payload[..at], &inner[comma + 1..], &payload[at + len..])
            }
            None => format!("{}[{}", &payload[..at], &payload[at + len..]),
        };
        let emptied = format!("{}[{}", &payload[..at], &payload[at + len..]);
        let doubled = format!("{}[{},{}{}", &payload[..at], inner, inner, &payload[at + len..]);
        for mutated in [without_first, emptied, doubled] {
            edits += 1;
            let target = Fmu::small("target");
            let (d, s) = target.restore_serialized(&reseal(&bytes, mutated.as_bytes()));
            assert!(matches!(d, Status::Ok | Status::Error), "{d:?}");
            if d == Status::Ok {
                assert!(matches!(s, Status::Ok | Status::Error), "fmi2SetFMUstate: {s:?}");
            }
            if (d, s) == (Status::Ok, Status::Ok) {
                accepted += 1;
                let t = target.last_successful_time();
                let status = target.do_step(t, 0.01);
                assert!(
                    matches!(status, Status::Ok | Status::Discard | Status::Error),
                    "a step from an accepted state at array {at} ({}) gave {status:?}: {:?}",
                    &payload[at.saturating_sub(40)..at],
                    target.messages()
                );
            }
        }
    }
    assert!(edits > 20, "the running state has many arrays ({edits} edits)");
    eprintln!("{edits} wrong-length states, {accepted} accepted by fmi2SetFMUstate and stepped");
}

/// (needs the core) Regression: a (crafted, checksum-valid) state whose simulation time
/// differs from its FMU time was accepted; the next fmi2DoStep then integrated from the
/// simulation's time to FMU time + h: from −1e308 practically forever. Now refused by
/// fmi2DeSerializeFMUstate.
#[test]
fn a_state_whose_simulation_time_differs_from_the_fmu_time_is_refused() {
    let fmu = Fmu::initialized_small("times", None);
    run_lateral(&fmu, 0.05, 0.0, 0.01, 2);
    let bytes = fmu.serialize_state();
    let payload = String::from_utf8(bytes[HEADER_LENGTH..].to_vec()).unwrap();
    let key = "\"simulation\":{\"time\":";
    let at = payload.find(key).expect("the simulation state starts with its time") + key.len();
    let end = at + payload[at..].find(',').unwrap();
    assert_eq!(&payload[at..end], "0.02");
    for other in ["-1e308", "0.0", "0.020000000000000004"] {
        let crafted = format!("{}{other}{}", &payload[..at], &payload[end..]);
        let target = Fmu::new("target");
        assert_eq!(
            target.restore_serialized(&reseal(&bytes, crafted.as_bytes())).0,
            Status::Error,
            "{other}"
        );
        target.assert_logged(&["differs from the FMU time"]);
    }
    // the genuine state is accepted
    assert_eq!(Fmu::new("genuine").restore_serialized(&bytes), (Status::Ok, Status::Ok));
}
