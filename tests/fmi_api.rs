//! The FMI 2.0 C API, in process: the exported `fmi2*` functions are called directly through
//! the rlib, as a master would call them through the shared library.
//!
//! Tests marked "(needs the core)" build a real `Simulation`; the others exercise the FMI layer
//! alone (arguments, state machine, logger, serialization) and never reach the solver.

use proptest::prelude::*;
use std::ffi::{c_char, CStr, CString};
use std::ptr::{null, null_mut};
use tankslosh::fmi::exports::*;
use tankslosh::fmi::guard::with_instance;
use tankslosh::fmi::snapshot::{fnv1a64, HEADER_LENGTH};
use tankslosh::fmi::state_machine::FmiFunction;
use tankslosh::fmi::types::{
    Component, FmuStatePointer, Status, FMI2_CO_SIMULATION, FMI2_FALSE, FMI2_MODEL_EXCHANGE,
    FMI2_TRUE,
};
use tankslosh::fmi::variables::{Causality, VariableType, VARIABLES};
use tankslosh::fmi::GUID;

mod common;
use common::*;

// ------------------------------------------------------------------------------------------
// Without the core: platform, instantiation, NULL handling, logger
// ------------------------------------------------------------------------------------------

#[test]
fn types_platform_and_version() {
    let platform = unsafe { CStr::from_ptr(fmi2GetTypesPlatform()) };
    let version = unsafe { CStr::from_ptr(fmi2GetVersion()) };
    assert_eq!(platform.to_str().unwrap(), "default");
    assert_eq!(version.to_str().unwrap(), "2.0");
}

#[test]
fn instantiate_refuses_wrong_guid_type_and_name() {
    let (c, log) =
        Fmu::try_new("tank", "{00000000-0000-0000-0000-000000000000}", FMI2_CO_SIMULATION);
    assert!(c.is_null());
    if recording_logger().is_some() {
        let records = log.lock().unwrap();
        assert_eq!(records.len(), 1);
        let r = &records[0];
        assert!(r.message.contains("GUID"), "{r:?}");
        assert_eq!(r.format, "%s", "the logger is always called with the format %s");
        assert_eq!(r.status, Status::Error.code());
        assert_eq!(r.instance, "tank");
        assert_eq!(r.category, "logStatusError");
    }
    let (c, log) = Fmu::try_new("tank", GUID, FMI2_MODEL_EXCHANGE);
    assert!(c.is_null());
    assert!(
        recording_logger().is_none() || log.lock().unwrap()[0].message.contains("co-simulation")
    );
    let (c, _) = Fmu::try_new("", GUID, FMI2_CO_SIMULATION);
    assert!(c.is_null(), "empty instance name");
    // NULL name, NULL GUID, NULL callbacks: NULL, no crash.
    let guid = CString::new(GUID).unwrap();
    let c =
        unsafe { fmi2Instantiate(null(), FMI2_CO_SIMULATION, guid.as_ptr(), null(), null(), 0, 0) };
    assert!(c.is_null());
    let name = CString::new("x").unwrap();
    let c =
        unsafe { fmi2Instantiate(name.as_ptr(), FMI2_CO_SIMULATION, null(), null(), null(), 0, 0) };
    assert!(c.is_null());
}

#[test]
fn instantiate_without_callbacks_works() {
    let name = CString::new("quiet").unwrap();
    let guid = CString::new(GUID).unwrap();
    let c = unsafe {
        fmi2Instantiate(name.as_ptr(), FMI2_CO_SIMULATION, guid.as_ptr(), null(), null(), 0, 1)
    };
    assert!(!c.is_null());
    // Errors with no logger are returned silently.
    assert_eq!(unsafe { fmi2DoStep(c, 0.0, 0.1, 0) }, Status::Error);
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn null_component_is_refused_by_every_function() {
    let c: Component = null_mut();
    let mut real = 0.0;
    let mut int = 0;
    let mut string: *const c_char = null();
    let mut state: FmuStatePointer = null_mut();
    let mut size = 0usize;
    let v = 1u32;
    let e = Status::Error;
    unsafe {
        assert_eq!(fmi2SetDebugLogging(c, 1, 0, null()), e);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), e);
        assert_eq!(fmi2EnterInitializationMode(c), e);
        assert_eq!(fmi2ExitInitializationMode(c), e);
        assert_eq!(fmi2Terminate(c), e);
        assert_eq!(fmi2Reset(c), e);
        assert_eq!(fmi2GetReal(c, &v, 1, &mut real), e);
        assert_eq!(fmi2GetInteger(c, &v, 1, &mut int), e);
        assert_eq!(fmi2GetBoolean(c, &v, 1, &mut int), e);
        assert_eq!(fmi2GetString(c, &v, 1, &mut string), e);
        assert_eq!(fmi2SetReal(c, &v, 1, &real), e);
        assert_eq!(fmi2SetInteger(c, &v, 1, &int), e);
        assert_eq!(fmi2SetBoolean(c, &v, 1, &int), e);
        assert_eq!(fmi2SetString(c, &v, 1, &string), e);
        assert_eq!(fmi2GetFMUstate(c, &mut state), e);
        assert_eq!(fmi2SetFMUstate(c, state), e);
        assert_eq!(fmi2FreeFMUstate(c, &mut state), e);
        assert_eq!(fmi2SerializedFMUstateSize(c, state, &mut size), e);
        assert_eq!(fmi2SerializeFMUstate(c, state, null_mut(), 0), e);
        assert_eq!(fmi2DeSerializeFMUstate(c, null(), 0, &mut state), e);
        assert_eq!(fmi2GetDirectionalDerivative(c, &v, 1, &v, 1, &real, &mut real), e);
        assert_eq!(fmi2SetRealInputDerivatives(c, &v, 1, &int, &real), e);
        assert_eq!(fmi2GetRealOutputDerivatives(c, &v, 1, &int, &mut real), e);
        assert_eq!(fmi2DoStep(c, 0.0, 0.01, 0), e);
        assert_eq!(fmi2CancelStep(c), e);
        assert_eq!(fmi2GetStatus(c, 0, &mut int), e);
        assert_eq!(fmi2GetRealStatus(c, 2, &mut real), e);
        assert_eq!(fmi2GetIntegerStatus(c, 0, &mut int), e);
        assert_eq!(fmi2GetBooleanStatus(c, 3, &mut int), e);
        assert_eq!(fmi2GetStringStatus(c, 1, &mut string), e);
        fmi2FreeInstance(c); // nothing happens
    }
}

#[test]
fn logger_escapes_hash_and_returns_environment() {
    let fmu = Fmu::new("hash#name");
    let category = CString::new("no#such").unwrap();
    let categories = [category.as_ptr()];
    assert_eq!(
        unsafe { fmi2SetDebugLogging(fmu.c, FMI2_TRUE, 1, categories.as_ptr()) },
        Status::Error
    );
    assert!(fmu.logged("no##such"), "{:?}", fmu.messages());
    let known = CString::new("logEvents").unwrap();
    let categories = [known.as_ptr()];
    assert_eq!(
        unsafe { fmi2SetDebugLogging(fmu.c, FMI2_TRUE, 1, categories.as_ptr()) },
        Status::Ok
    );
    assert_eq!(unsafe { fmi2SetDebugLogging(fmu.c, FMI2_FALSE, 0, null()) }, Status::Ok);
    // NULL category array with a nonzero count
    assert_eq!(unsafe { fmi2SetDebugLogging(fmu.c, FMI2_TRUE, 2, null()) }, Status::Error);
}

// ------------------------------------------------------------------------------------------
// Without the core: state machine and values
// ------------------------------------------------------------------------------------------

#[test]
fn do_step_before_initialization_is_an_illegal_call() {
    let fmu = Fmu::new("early");
    assert_eq!(fmu.do_step(0.0, 0.01), Status::Error);
    assert!(
        fmu.logged("fmi2DoStep: Illegal call sequence in state instantiated"),
        "{:?}",
        fmu.messages()
    );
    assert_eq!(fmu.enter(), Status::Ok);
    assert_eq!(fmu.do_step(0.0, 0.01), Status::Error);
    assert!(fmu.logged("fmi2DoStep: Illegal call sequence in state initializationMode"));
}

#[test]
fn state_machine_refuses_out_of_order_calls() {
    let fmu = Fmu::new("order");
    let mut real = 0.0;
    let mut int = 0;
    let mut string: *const c_char = null();
    unsafe {
        assert_eq!(fmi2ExitInitializationMode(fmu.c), Status::Error, "exit before enter");
        assert_eq!(fmi2Terminate(fmu.c), Status::Error, "terminate before init");
        assert_eq!(fmu.get_real("tank.x").0, Status::Error, "get in the instantiated state");
        assert_eq!(fmi2GetBooleanStatus(fmu.c, 3, &mut int), Status::Error);
        assert_eq!(fmi2CancelStep(fmu.c), Status::Error);
        assert!(fmu.logged("fmi2CancelStep: Illegal call sequence"));
        assert_eq!(fmu.setup(0.0, Some(4.0)), Status::Ok);
        assert_eq!(fmu.enter(), Status::Ok);
        assert_eq!(fmu.enter(), Status::Error, "enter twice");
        assert!(fmu.logged(
            "fmi2EnterInitializationMode: Illegal call sequence in state initializationMode"
        ));
        assert_eq!(fmu.setup(0.0, Some(4.0)), Status::Error, "setup in initialization mode");
        let v = vr("force.x");
        assert_eq!(
            fmi2GetDirectionalDerivative(fmu.c, &v, 1, &v, 1, &real, &mut real),
            Status::Error
        );
        assert!(fmu.logged("not supported"));
        assert_eq!(fmi2GetRealOutputDerivatives(fmu.c, &v, 1, &1, &mut real), Status::Error);
        assert_eq!(fmi2GetStringStatus(fmu.c, 1, &mut string), Status::Error);
        // Reset works from initialization mode and returns to instantiated.
        assert_eq!(fmi2Reset(fmu.c), Status::Ok);
        assert_eq!(fmu.get_real("tank.x").0, Status::Error, "instantiated again");
        assert_eq!(fmu.enter(), Status::Ok);
    }
}

#[test]
fn setup_experiment_checks_its_times() {
    let fmu = Fmu::new("times");
    assert_eq!(fmu.setup(1.0, Some(0.5)), Status::Error);
    assert_eq!(fmu.setup(f64::NAN, None), Status::Error);
    assert_eq!(fmu.setup(0.0, Some(f64::INFINITY)), Status::Error);
    assert_eq!(fmu.setup(0.5, Some(2.0)), Status::Ok);
}

#[test]
fn unknown_value_references_and_wrong_types_are_refused() {
    let fmu = Fmu::new("refs");
    let value = 1.0;
    assert_eq!(unsafe { fmi2SetReal(fmu.c, &9999, 1, &value) }, Status::Error);
    assert!(fmu.logged("unknown value reference 9999"));
    assert_eq!(fmu.set_integer("tank.x", 3), Status::Error, "tank.x is a Real");
    assert!(fmu.logged("tank.x of type Real"));
    assert_eq!(
        unsafe { fmi2SetReal(fmu.c, &vr("mesh.nx"), 1, &value) },
        Status::Error,
        "mesh.nx is an Integer"
    );
    assert_eq!(fmu.set_real("force.x", 1.0), Status::Error, "outputs cannot be set");
    assert!(fmu.logged("force.x is an output"));
    let s = CString::new("x").unwrap();
    assert_eq!(
        unsafe { fmi2SetString(fmu.c, &1, 1, &s.as_ptr()) },
        Status::Error,
        "tank.x is not a String"
    );
    assert!(fmu.logged("tank.x of type Real"));
    assert_eq!(
        unsafe { fmi2SetString(fmu.c, &9999, 1, &s.as_ptr()) },
        Status::Error,
        "unknown String reference"
    );
    assert!(fmu.logged("unknown value reference 9999"));
    let mut out: *const c_char = null();
    assert_eq!(unsafe { fmi2GetString(fmu.c, &9999, 1, &mut out) }, Status::Error);
    // zero-length calls with NULL arrays are fine; nonzero counts with NULL arrays are not
    assert_eq!(unsafe { fmi2SetReal(fmu.c, null(), 0, null()) }, Status::Ok);
    assert_eq!(unsafe { fmi2SetReal(fmu.c, null(), 2, &value) }, Status::Error);
    assert!(fmu.logged("vr is NULL"));
    assert_eq!(unsafe { fmi2SetReal(fmu.c, &1, 1, null()) }, Status::Error);
    assert_eq!(unsafe { fmi2SetString(fmu.c, null(), 0, null()) }, Status::Ok);
}

#[test]
fn inputs_and_parameters_are_stored_before_initialization() {
    let fmu = Fmu::new("store");
    // inputs before fmi2SetupExperiment
    assert_eq!(fmu.set_real("tank.y", 0.25), Status::Ok);
    assert_eq!(fmu.set_real("fill.height", 1.2), Status::Ok);
    assert_eq!(fmu.set_integer("mesh.nx", 3), Status::Ok);
    assert_eq!(fmu.set_boolean("motion.velocityInputs", true), Status::Ok);
    assert_eq!(fmu.setup(0.0, None), Status::Ok);
    assert_eq!(fmu.enter(), Status::Ok);
    assert_eq!(fmu.real("tank.y"), 0.25);
    assert_eq!(fmu.real("fill.height"), 1.2);
    assert_eq!(fmu.integer("mesh.nx"), 3);
    let mut b = 0;
    assert_eq!(
        unsafe { fmi2GetBoolean(fmu.c, &vr("motion.velocityInputs"), 1, &mut b) },
        Status::Ok
    );
    assert_eq!(b, FMI2_TRUE);
    // start values
    assert_eq!(fmu.real("tank.radius"), 1.4);
    assert_eq!(fmu.real("liquid.viscosity"), 9.3e-4);
    assert_eq!(
        fmu.integer("solver.method"),
        tankslosh::SimulationConfig::default().solver.method.code()
    );
    // fmi2Reset restores start values and zero inputs
    assert_eq!(unsafe { fmi2Reset(fmu.c) }, Status::Ok);
    assert_eq!(fmu.enter(), Status::Ok);
    assert_eq!(fmu.real("tank.y"), 0.0);
    assert_eq!(fmu.real("fill.height"), 1.4);
    assert_eq!(
        fmu.integer("mesh.nx"),
        tankslosh::SimulationConfig::default().mesh.nx as i32,
        "the start value"
    );
}

#[test]
fn non_finite_values_are_refused_by_set_real_and_again_at_initialization() {
    let fmu = Fmu::new("nan");
    assert_eq!(fmu.set_real("tank.y", 0.5), Status::Ok);
    assert_eq!(fmu.set_real("tank.y", f64::NAN), Status::Error);
    assert!(fmu.logged("tank.y = NaN is not finite"), "{:?}", fmu.messages());
    assert_eq!(fmu.set_real("fill.height", f64::INFINITY), Status::Error);
    assert!(fmu.logged("fill.height = inf is not finite"));
    assert_eq!(fmu.enter(), Status::Ok);
    assert_eq!(fmu.real("tank.y"), 0.5, "the previous value is kept");
    // a master that ignored the status is refused again
    assert_eq!(fmu.exit(), Status::Error);
    assert!(
        fmu.logged("fmi2ExitInitializationMode: tank.y was set to NaN"),
        "{:?}",
        fmu.messages()
    );
    // an array call sets the finite elements and refuses the others
    let refs = [vr("tank.x"), vr("tank.z")];
    let values = [0.1, f64::NEG_INFINITY];
    assert_eq!(unsafe { fmi2SetReal(fmu.c, refs.as_ptr(), 2, values.as_ptr()) }, Status::Error);
    assert_eq!(fmu.real("tank.x"), 0.1);
    assert_eq!(fmu.real("tank.z"), 0.0);
}

#[test]
fn invalid_parameters_are_reported_at_exit_initialization_with_their_range() {
    let fmu = Fmu::new("range");
    assert_eq!(fmu.set_real("fill.height", 5.0), Status::Ok);
    assert_eq!(fmu.enter(), Status::Ok);
    assert_eq!(fmu.exit(), Status::Error);
    assert!(
        fmu.logged("fill.height = 5 is not allowed: 0 < fill.height < 2.8"),
        "{:?}",
        fmu.messages()
    );
    // still in initialization mode: the parameter can be corrected
    assert_eq!(fmu.set_real("fill.height", 1.0), Status::Ok);
    assert_eq!(fmu.set_integer("solver.method", 7), Status::Ok);
    assert_eq!(fmu.exit(), Status::Error);
    assert!(fmu.logged("solver.method = 7 is not allowed"), "{:?}", fmu.messages());
    assert_eq!(fmu.set_integer("solver.method", 2), Status::Ok);
    assert_eq!(fmu.set_integer("mesh.ny", -1), Status::Ok);
    assert_eq!(fmu.exit(), Status::Error);
    assert!(fmu.logged("mesh.ny = -1 is not allowed"));
    assert_eq!(fmu.set_integer("mesh.ny", 0), Status::Ok);
    assert_eq!(fmu.exit(), Status::Error);
    assert!(fmu.logged("an integer 1 ≤ mesh.ny ≤ 32"));
}

#[test]
fn input_derivatives_only_for_pose_inputs() {
    let fmu = Fmu::new("derivatives");
    let (y, vx) = (vr("tank.y"), vr("tank.vx"));
    unsafe {
        assert_eq!(fmi2SetRealInputDerivatives(fmu.c, &y, 1, &1, &0.3), Status::Ok);
        assert_eq!(fmi2SetRealInputDerivatives(fmu.c, &y, 1, &2, &-0.1), Status::Ok);
        assert_eq!(fmi2SetRealInputDerivatives(fmu.c, &y, 1, &3, &0.0), Status::Error, "order 3");
        assert_eq!(
            fmi2SetRealInputDerivatives(fmu.c, &vx, 1, &1, &0.0),
            Status::Error,
            "velocity input"
        );
        assert_eq!(
            fmi2SetRealInputDerivatives(fmu.c, &vr("fill.height"), 1, &1, &0.0),
            Status::Error
        );
        assert_eq!(fmi2SetRealInputDerivatives(fmu.c, &y, 1, &1, &f64::NAN), Status::Error);
        assert_eq!(fmi2SetRealInputDerivatives(fmu.c, &y, 1, null(), &0.0), Status::Error);
    }
}

/// A panic inside a call becomes fmi2Fatal, and the instance then refuses everything but
/// fmi2FreeInstance; another instance is not affected.
#[test]
fn panic_becomes_fatal_and_instance_refuses_further_calls() {
    let fmu = Fmu::new("doomed");
    let other = Fmu::new("bystander");
    let status =
        unsafe { with_instance(fmu.c, FmiFunction::SetReal, |_| panic!("injected failure")) };
    assert_eq!(status, Status::Fatal);
    assert!(fmu.logged("injected failure"), "{:?}", fmu.messages());
    if recording_logger().is_some() {
        assert!(fmu.log.lock().unwrap().iter().any(|r| r.status == Status::Fatal.code()));
    }
    assert_eq!(fmu.set_real("tank.x", 1.0), Status::Error);
    assert_eq!(unsafe { fmi2Reset(fmu.c) }, Status::Error);
    assert_eq!(fmu.enter(), Status::Error);
    assert!(fmu.logged("Illegal call sequence in state fatal"));
    assert_eq!(other.set_real("tank.x", 1.0), Status::Ok);
    // drop → fmi2FreeInstance, accepted in the fatal state
}

// ------------------------------------------------------------------------------------------
// Without the core: FMU state and serialization
// ------------------------------------------------------------------------------------------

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

/// Rewrites the header of a mutated payload so that it passes the length and checksum checks
/// (to exercise the JSON parser and the snapshot check, not only the checksum).
fn reseal(bytes: &[u8], payload: &[u8]) -> Vec<u8> {
    let mut out = bytes[..HEADER_LENGTH].to_vec();
    out[50..58].copy_from_slice(&(payload.len() as u64).to_le_bytes());
    out[58..66].copy_from_slice(&fnv1a64(payload).to_le_bytes());
    out.extend_from_slice(payload);
    out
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

// ------------------------------------------------------------------------------------------
// With the core: a running simulation
// ------------------------------------------------------------------------------------------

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

/// (needs the core) fixed parameters cannot change after initialization; inputs can; NaN
/// inputs are refused by fmi2SetReal and again by fmi2DoStep.
#[test]
fn after_initialization_parameters_are_fixed_and_nan_inputs_block_steps() {
    let fmu = Fmu::initialized("fixed", None);
    assert_eq!(fmu.set_real("fill.height", 1.0), Status::Error);
    assert!(fmu.logged("fill.height is a fixed parameter"));
    assert_eq!(fmu.set_integer("mesh.nx", 3), Status::Error);
    assert!(fmu.logged("mesh.nx is a fixed parameter"));
    assert_eq!(fmu.set_real("tank.y", 0.001), Status::Ok);
    assert_eq!(fmu.set_real("tank.x", f64::NAN), Status::Error);
    assert_eq!(fmu.do_step(0.0, 0.01), Status::Error);
    assert!(fmu.logged("fmi2DoStep: tank.x was set to NaN"));
    assert_eq!(fmu.set_real("tank.x", 0.0), Status::Ok);
    assert_eq!(fmu.do_step(0.0, 0.01), Status::Ok, "{:?}", fmu.messages());
    // fmi2Reset after initialization: back to instantiated, start values
    assert_eq!(unsafe { fmi2Reset(fmu.c) }, Status::Ok);
    assert_eq!(fmu.do_step(0.01, 0.01), Status::Error);
    assert_eq!(fmu.enter(), Status::Ok);
    assert_eq!(fmu.real("tank.y"), 0.0);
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

/// (needs the core) instances stepped from parallel threads match a sequential run.
#[test]
fn instances_on_parallel_threads_match_sequential_runs() {
    let sequential = run_lateral(&Fmu::initialized("sequential", None), 0.1, 0.0, 0.01, 10);
    let handles: Vec<_> = (0..4)
        .map(|i| {
            let fmu = Fmu::initialized(&format!("thread{i}"), None);
            std::thread::spawn(move || run_lateral(&fmu, 0.1, 0.0, 0.01, 10))
        })
        .collect();
    for handle in handles {
        assert_eq!(handle.join().unwrap(), sequential);
    }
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

// ------------------------------------------------------------------------------------------
// The String parameter output.directory and the VTK output (issue 8)
// ------------------------------------------------------------------------------------------

fn scratch_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("tankslosh-fmi-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn vtu_files(dir: &std::path::Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|d| d.flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect())
        .unwrap_or_default();
    names.sort();
    names
}

#[test]
fn output_directory_is_a_string_parameter() {
    let fmu = Fmu::new("strings");
    assert_eq!(
        fmu.set_string("output.directory", "before init"),
        Status::Ok,
        "settable when instantiated"
    );
    assert_eq!(fmu.setup(0.0, None), Status::Ok);
    assert_eq!(fmu.enter(), Status::Ok, "fmi2GetString is allowed from initialization mode on");
    assert_eq!(fmu.string("output.directory"), "before init");
    assert_eq!(fmu.set_string("output.directory", "some/dir ü"), Status::Ok);
    assert_eq!(fmu.string("output.directory"), "some/dir ü");
    // two at once, and the pointers of one call stay valid while reading them
    let refs = [vr("output.directory"), vr("output.directory")];
    let mut out = [null::<c_char>(); 2];
    assert_eq!(unsafe { fmi2GetString(fmu.c, refs.as_ptr(), 2, out.as_mut_ptr()) }, Status::Ok);
    assert_eq!(
        (c_text(out[0]), c_text(out[1])),
        ("some/dir ü".to_string(), "some/dir ü".to_string())
    );
    // a NULL string is refused, the value kept
    let strings: [*const c_char; 1] = [null()];
    assert_eq!(
        unsafe { fmi2SetString(fmu.c, &vr("output.directory"), 1, strings.as_ptr()) },
        Status::Error
    );
    assert!(fmu.logged("value[0]"));
    assert_eq!(fmu.string("output.directory"), "some/dir ü");
    // a String reference through the other getters is a type error
    let mut x = 0.0;
    assert_eq!(unsafe { fmi2GetReal(fmu.c, &vr("output.directory"), 1, &mut x) }, Status::Error);
    assert!(fmu.logged("output.directory of type String"));
    // fixed: refused after initialization
    assert_eq!(fmu.set_string("output.directory", ""), Status::Ok);
    assert_eq!(fmu.exit(), Status::Ok);
    assert_eq!(fmu.string("output.directory"), "", "empty: off");
    assert_eq!(fmu.set_string("output.directory", "late"), Status::Error);
    assert!(fmu.logged("fixed parameter"));
    // the parameters are part of a saved state
    let bytes = fmu.serialize_state();
    let text = String::from_utf8_lossy(&bytes[HEADER_LENGTH..]).into_owned();
    assert!(text.contains("\"String\":\"\""), "{}", &text[..200.min(text.len())]);
}

#[test]
fn output_interval_and_points_are_checked_at_initialization() {
    let fmu = Fmu::new("bad-interval");
    assert_eq!(fmu.set_real("output.interval", 0.0), Status::Ok);
    assert_eq!(fmu.enter(), Status::Ok);
    assert_eq!(fmu.exit(), Status::Error);
    assert!(fmu.logged("output.interval"), "{:?}", fmu.messages());
    assert_eq!(fmu.set_real("output.interval", 0.05), Status::Ok);
    assert_eq!(fmu.set_integer("output.pointsPerEdge", 2), Status::Ok);
    assert_eq!(fmu.exit(), Status::Error);
    assert!(fmu.logged("output.pointsPerEdge"));
    assert_eq!(fmu.set_integer("output.pointsPerEdge", 4), Status::Ok);
    assert_eq!(fmu.exit(), Status::Ok, "{:?}", fmu.messages());
}

/// (needs the core) snapshots at t0 and every interval, the collection rewritten each time,
/// the tank once; a rewind drops the later entries; nothing written with the directory empty.
#[test]
fn vtk_snapshots_are_written_every_interval() {
    let dir = scratch_dir("series");
    let fmu = Fmu::new("vtk");
    for (name, value) in
        [("mesh.nx", 1), ("mesh.ny", 1), ("mesh.nz", 1), ("output.pointsPerEdge", 3)]
    {
        assert_eq!(fmu.set_integer(name, value), Status::Ok);
    }
    assert_eq!(fmu.set_string("output.directory", dir.to_str().unwrap()), Status::Ok);
    assert_eq!(fmu.set_real("output.interval", 0.03), Status::Ok);
    assert_eq!(fmu.setup(0.0, None), Status::Ok);
    assert_eq!(fmu.enter(), Status::Ok);
    assert_eq!(fmu.exit(), Status::Ok, "{:?}", fmu.messages());
    assert_eq!(vtu_files(&dir), ["liquid.pvd", "liquid_000000.vtu", "tank.vtu"]);
    run_lateral(&fmu, 0.1, 0.0, 0.01, 4);
    let bytes = fmu.serialize_state(); // at t = 0.04
    run_lateral(&fmu, 0.1, 0.04, 0.01, 6); // to 0.10: snapshots at 0.03, 0.06, 0.09
    let pvd = std::fs::read_to_string(dir.join("liquid.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 4, "{pvd}");
    assert!(dir.join("liquid_000003.vtu").is_file());
    let snapshot = std::fs::read_to_string(dir.join("liquid_000003.vtu")).unwrap();
    assert!(snapshot.contains("NumberOfPoints=\"27\" NumberOfCells=\"8\""));
    assert!(
        snapshot.contains("Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">0.09"),
        "time of the 4th snapshot"
    );
    // rewind to 0.04: the collection keeps 0 and 0.03
    assert_eq!(fmu.restore_serialized(&bytes), (Status::Ok, Status::Ok));
    let pvd = std::fs::read_to_string(dir.join("liquid.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 2, "{pvd}");
    run_lateral(&fmu, 0.1, 0.04, 0.01, 2);
    assert_eq!(
        std::fs::read_to_string(dir.join("liquid.pvd")).unwrap().matches("<DataSet").count(),
        3
    );
    drop(fmu);
    let _ = std::fs::remove_dir_all(&dir);
}

/// (needs the core) an unwritable directory: one warning, the steps still succeed.
#[test]
fn vtk_output_errors_warn_once_and_never_fail_a_step() {
    let blocker = scratch_dir("blocker");
    std::fs::write(&blocker, b"a file, not a directory").unwrap();
    let fmu = Fmu::new("vtk-error");
    for (name, value) in [("mesh.nx", 1), ("mesh.ny", 1), ("mesh.nz", 1)] {
        assert_eq!(fmu.set_integer(name, value), Status::Ok);
    }
    assert_eq!(
        fmu.set_string("output.directory", blocker.join("sub").to_str().unwrap()),
        Status::Ok
    );
    assert_eq!(fmu.set_real("output.interval", 0.01), Status::Ok);
    assert_eq!(fmu.setup(0.0, None), Status::Ok);
    assert_eq!(fmu.enter(), Status::Ok);
    assert_eq!(fmu.exit(), Status::Ok, "an output error does not fail initialization");
    run_lateral(&fmu, 0.1, 0.0, 0.01, 3);
    let warnings =
        fmu.messages().iter().filter(|m| m.contains("cannot write the VTK output")).count();
    if recording_logger().is_some() {
        assert_eq!(warnings, 1, "{:?}", fmu.messages());
    }
    drop(fmu);
    let _ = std::fs::remove_file(&blocker);
}
