//! fmi2DoStep and the status functions (§4.2.2, §4.2.3): outputs after initialization, communication-point checks, discarded steps, several instances and threads.

use super::support::*;
use tankslosh::fmi::exports::*;
use tankslosh::fmi::types::{Status, FMI2_FALSE, FMI2_TRUE};
use tankslosh::fmi::variables::{Causality, VariableType, VARIABLES};

/// (needs the core) fmpy reads outputs right after fmi2ExitInitializationMode.
#[test]
fn outputs_are_valid_right_after_exit_initialization() {
    let fmu = Fmu::initialized("outputs", Some(4.0));
    for v in VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output && v.variable_type == VariableType::Real)
    {
        let x = fmu.real(v.name);
        assert!(x.is_finite(), "{} = {x}", v.name);
    }
    let mass = fmu.real("liquid.mass");
    let config = tankslosh::SimulationConfig::default();
    let full = std::f64::consts::PI
        * config.tank.radius.powi(2)
        * config.tank.cylinder_length
        * config.liquid.density;
    assert!(
        (mass - 0.5 * full).abs() < 0.02 * full,
        "half-full tank: mass {mass} vs {}",
        0.5 * full
    );
    let fz = fmu.real("force.z");
    assert!(
        (fz + mass * config.gravity).abs() < 0.02 * mass * config.gravity,
        "at rest the liquid weighs on the tank: {fz}"
    );
    let mut status = -1;
    assert_eq!(unsafe { fmi2GetStatus(fmu.c, 0, &mut status) }, Status::Ok);
    assert_eq!(status, Status::Ok.code());
}

/// (needs the core) the communication-point checks of fmi2DoStep, and the status functions.
#[test]
fn do_step_checks_time_and_reports_status() {
    let fmu = Fmu::initialized("steps", Some(0.05));
    assert_eq!(fmu.do_step(0.001, 0.01), Status::Error, "wrong communication point");
    assert!(fmu.logged("does not match the FMU time"));
    assert_eq!(fmu.do_step(0.0, 0.0), Status::Error, "h = 0");
    assert_eq!(fmu.do_step(0.0, -0.01), Status::Error);
    assert_eq!(fmu.do_step(0.0, 0.06), Status::Error, "past stopTime");
    assert!(fmu.logged("past stopTime"));
    // an accumulating master: t += h, a few ulps off the FMU's own time
    let h = 0.01;
    let mut t = 0.0;
    for _ in 0..5 {
        assert_eq!(fmu.do_step(t, h), Status::Ok, "t = {t}: {:?}", fmu.messages());
        t += h;
    }
    let mut last = f64::NAN;
    assert_eq!(unsafe { fmi2GetRealStatus(fmu.c, 2, &mut last) }, Status::Ok);
    assert_eq!(last, 0.05, "the stop time is reached exactly");
    let mut terminated = FMI2_TRUE;
    assert_eq!(unsafe { fmi2GetBooleanStatus(fmu.c, 3, &mut terminated) }, Status::Ok);
    assert_eq!(terminated, FMI2_FALSE);
    assert!(fmu.integer("solver.steps") > 0);
    assert_eq!(unsafe { fmi2Terminate(fmu.c) }, Status::Ok);
    assert_eq!(fmu.do_step(0.05, 0.01), Status::Error, "terminated");
    assert!(fmu.real("force.z").is_finite(), "outputs readable after termination");
}

/// (needs the core) The communication point must match the FMU time within the tolerance
/// (1e-9·max(1, |t|) + 4 ulp·h): a few ulps off is accepted, 1e-6 s off is refused; NaN and
/// infinite times and steps, h = 0, h < 0, a step past the stop time are refused; a refused
/// call changes nothing (the next correct step gives the same outputs as without it).
#[test]
fn do_step_arguments_are_checked_and_a_refusal_changes_nothing() {
    let h = 0.01;
    let reference = Fmu::initialized_small("reference", Some(0.1));
    let expected = run_lateral(&reference, 0.05, 0.0, h, 3);

    let fmu = Fmu::initialized_small("checked", Some(0.1));
    let mut got = Vec::new();
    for n in 0..3 {
        let t = n as f64 * h;
        assert_eq!(fmu.set_real("tank.y", lateral(0.05, t)), Status::Ok);
        for (bad_t, bad_h, why) in [
            (t + 1e-6, h, "does not match the FMU time"),
            (t - 1e-6, h, "does not match the FMU time"),
            (t + 1.0, h, "does not match the FMU time"),
            (f64::NAN, h, "must be finite"),
            (f64::INFINITY, h, "must be finite"),
            (t, 0.0, "must be finite and > 0"),
            (t, -h, "must be finite and > 0"),
            (t, -0.0, "must be finite and > 0"),
            (t, f64::NAN, "must be finite and > 0"),
            (t, f64::INFINITY, "must be finite and > 0"),
            (t, f64::MIN_POSITIVE, "the target must lie ahead"),
            (t, 1e-15, "the target must lie ahead"),
            (t, 0.2, "goes past stopTime = 0.1"),
        ] {
            fmu.clear_log();
            let status = fmu.do_step(bad_t, bad_h);
            assert_eq!(status, Status::Error, "doStep({bad_t}, {bad_h})");
            fmu.assert_logged(&["fmi2DoStep", why]);
            assert_eq!(fmu.last_successful_time(), t);
        }
        // within the tolerance: a few ulps off, as fmpy's t_next − t and accumulating masters do
        let off = if n == 1 { t + 2.0 * f64::EPSILON } else { t };
        assert_eq!(fmu.do_step(off, h), Status::Ok, "{:?}", fmu.messages());
        got.push(fmu.output_bits());
    }
    assert_eq!(got, expected, "refused calls changed nothing");
    // a step ending within the tolerance of stopTime lands exactly on it
    for _ in 3..9 {
        let t = fmu.last_successful_time();
        assert_eq!(fmu.do_step(t, h), Status::Ok);
    }
    let t = fmu.last_successful_time();
    assert_eq!(fmu.do_step(t, 0.1 - t + 1e-12), Status::Ok, "within the tolerance of stopTime");
    assert_eq!(fmu.last_successful_time(), 0.1, "snapped to stopTime");
    assert_eq!(fmu.do_step(0.1, h), Status::Error, "at stopTime, any further step goes past it");
}

/// (needs the core) Regression: a step so short that the time cannot move (h = 1e-300, or
/// 1e-15 at t = 0.01) used to put the instance in the *error* state (the core's
/// "target must lie ahead" went to the catch-all), so every later fmi2DoStep was an illegal
/// call. Now fmi2Error without a state change: the next correct step works.
#[test]
fn a_step_too_short_to_advance_is_refused_and_the_instance_stays_usable() {
    let fmu = Fmu::initialized_small("tiny-step", None);
    assert_eq!(fmu.do_step(0.0, 0.01), Status::Ok);
    for h in [1e-300, 1e-15, f64::MIN_POSITIVE] {
        assert_eq!(fmu.do_step(0.01, h), Status::Error, "h = {h}");
        fmu.assert_logged(&["fmi2DoStep", "the target must lie ahead"]);
    }
    assert_eq!(fmu.do_step(0.01, 0.01), Status::Ok, "still stepComplete: {:?}", fmu.messages());
    assert_eq!(fmu.last_successful_time(), 0.02);
}

/// (needs the core) input derivatives are accepted after initialization and cleared per step.
#[test]
fn input_derivatives_drive_a_step() {
    let fmu = Fmu::initialized("derivatives-run", None);
    let y = vr("tank.y");
    assert_eq!(unsafe { fmi2SetRealInputDerivatives(fmu.c, &y, 1, &1, &0.1) }, Status::Ok);
    assert_eq!(fmu.do_step(0.0, 0.01), Status::Ok, "{:?}", fmu.messages());
    assert!(fmu.real("force.y").is_finite());
}

/// (needs the core) two instances stepped alternately give the same results as one alone: no
/// shared state.
#[test]
fn two_instances_equal_one_instance() {
    let alone = Fmu::initialized("alone", None);
    let reference = run_lateral(&alone, 0.1, 0.0, 0.01, 20);
    let a = Fmu::initialized("a", None);
    let b = Fmu::initialized("b", None);
    for (n, expected) in reference.iter().enumerate() {
        let t = n as f64 * 0.01;
        for fmu in [&a, &b] {
            assert_eq!(fmu.set_real("tank.y", lateral(0.1, t)), Status::Ok);
            assert_eq!(fmu.do_step(t, 0.01), Status::Ok);
        }
        assert_eq!(&a.output_bits(), expected, "instance a at step {n}");
        assert_eq!(&b.output_bits(), expected, "instance b at step {n}");
    }
}

/// (needs the core) Eight instances with eight different inputs (amplitudes) and parameters,
/// stepped from eight threads at once, give outputs bit-identical to the same eight runs one
/// after another.
#[test]
fn eight_instances_on_eight_threads_match_sequential_runs() {
    const N: usize = 8;
    const STEPS: usize = 8;
    let make = |i: usize| {
        let fmu = Fmu::small(&format!("car{i}"));
        assert_eq!(fmu.set_real("fill.height", 0.8 + 0.1 * i as f64), Status::Ok);
        fmu.initialize(None);
        fmu
    };
    let amplitude = |i: usize| 0.02 * (i + 1) as f64;
    let sequential: Vec<_> =
        (0..N).map(|i| run_lateral(&make(i), amplitude(i), 0.0, 0.01, STEPS)).collect();
    let barrier = std::sync::Arc::new(std::sync::Barrier::new(N));
    let handles: Vec<_> = (0..N)
        .map(|i| {
            let fmu = make(i);
            let barrier = barrier.clone();
            std::thread::spawn(move || {
                barrier.wait(); // all eight step at the same time
                run_lateral(&fmu, amplitude(i), 0.0, 0.01, STEPS)
            })
        })
        .collect();
    for (i, handle) in handles.into_iter().enumerate() {
        assert_eq!(handle.join().unwrap(), sequential[i], "instance {i}");
    }
    assert_ne!(sequential[0], sequential[1], "the runs differ (else the test proves little)");
}

/// (needs the core) A step that cannot be completed is fmi2Discard: fmi2LastSuccessfulTime
/// is the step's start, the outputs are those of the last good state (finite, bit-identical),
/// further steps are refused until the master restores a state; after fmi2SetFMUstate of an
/// earlier state the master retries with smaller steps and reaches the same time. The result
/// of the retry equals the same run done without the failed step (the discard left no trace).
#[test]
fn divergence_is_discarded_and_the_master_can_restore_and_retry() {
    let h = 0.01;
    let fmu = Fmu::initialized_small("diverge", None);
    run_lateral(&fmu, 0.05, 0.0, h, 3);
    let t1 = 3.0 * h;
    let saved = fmu.get_state();
    let good = fmu.output_bits();

    // the master's input jumps by 10 km within one step: the core diverges
    assert_eq!(fmu.set_real("tank.y", JUMP), Status::Ok);
    fmu.clear_log();
    let status = fmu.do_step(t1, h);
    assert_eq!(status, Status::Discard, "{:?}", fmu.messages());
    // the divergence shows as a failed Newton iteration or as a non-finite state, depending
    // on the iteration matrix's factorization; either way the step is discarded with its cause
    let causes = ["Newton iteration failed", "the liquid state became non-finite"];
    assert!(
        causes.iter().any(|c| fmu.logged_all(&[
            "fmi2DoStep",
            "discarded",
            c,
            "the last good state is kept"
        ])),
        "no discard message with a cause in {:#?}",
        fmu.messages()
    );
    assert!(
        fmu.log.lock().unwrap().iter().any(|r| r.status == Status::Discard.code()),
        "logged as fmi2Discard"
    );
    assert_eq!(
        fmu.last_successful_time(),
        t1,
        "fmi2LastSuccessfulTime is the start of the failed step"
    );
    let mut terminated = FMI2_TRUE;
    assert_eq!(unsafe { fmi2GetBooleanStatus(fmu.c, 3, &mut terminated) }, Status::Ok);
    assert_eq!(terminated, FMI2_FALSE, "a discard is no wish to stop: fmpy retries");
    let after = fmu.output_bits();
    assert_eq!(after, good, "the outputs are those of the last good state");
    for v in real_variables(Causality::Output) {
        assert!(fmu.real(v.name).is_finite(), "{}", v.name);
    }
    // stepFailed: no further step until a state is restored
    assert_eq!(fmu.do_step(t1, h), Status::Error);
    fmu.assert_logged(&[
        "Illegal call sequence in state stepFailed",
        "restore a state with fmi2SetFMUstate",
    ]);

    // restore the saved state (here the same time) and retry the span with smaller steps
    // and a moderate input
    assert_eq!(unsafe { fmi2SetFMUstate(fmu.c, saved) }, Status::Ok, "{:?}", fmu.messages());
    assert_eq!(fmu.output_bits(), good, "restored");
    assert_eq!(fmu.set_real("tank.y", lateral(0.05, t1)), Status::Ok);
    assert_eq!(fmu.do_step(t1, h / 2.0), Status::Ok, "{:?}", fmu.messages());
    assert_eq!(fmu.do_step(t1 + h / 2.0, h / 2.0), Status::Ok);
    let retried = fmu.output_bits();
    assert_eq!(fmu.last_successful_time(), t1 + h / 2.0 + h / 2.0);
    fmu.free_state(saved);

    // the same run without the failed attempt
    let clean = Fmu::initialized_small("clean", None);
    run_lateral(&clean, 0.05, 0.0, h, 3);
    assert_eq!(clean.set_real("tank.y", lateral(0.05, t1)), Status::Ok);
    assert_eq!(clean.do_step(t1, h / 2.0), Status::Ok);
    assert_eq!(clean.do_step(t1 + h / 2.0, h / 2.0), Status::Ok);
    assert_eq!(retried, clean.output_bits(), "the discarded step left no trace");
}
