//! Creation, initialization, termination, reset and the fatal state (FMI 2.0 standard §2.1.5, §2.1.6, §2.1.3): the state machine of §4.2.4 as a master meets it.

use super::support::*;
use std::ffi::{c_char, c_int, CStr, CString};
use std::ptr::{null, null_mut};
use tankslosh::fmi::exports::*;
use tankslosh::fmi::guard::with_instance;
use tankslosh::fmi::state_machine::FmiFunction;
use tankslosh::fmi::types::{
    Component, FmuStatePointer, Status, FMI2_CO_SIMULATION, FMI2_MODEL_EXCHANGE, FMI2_TRUE,
};
use tankslosh::fmi::GUID;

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

/// Before initialization, DoStep, status queries and output reads are illegal calls with a
/// message; they leave the instance usable.
#[test]
fn calls_before_initialization_are_refused_with_a_message() {
    let fmu = Fmu::small("early");
    let mut x = 0.0;
    unsafe {
        assert_eq!(fmu.do_step(0.0, 0.01), Status::Error);
        fmu.assert_logged(&[
            "fmi2DoStep: Illegal call sequence in state instantiated",
            "call fmi2EnterInitializationMode",
        ]);
        assert_eq!(fmi2GetRealStatus(fmu.c, 2, &mut x), Status::Error);
        assert_eq!(fmi2Terminate(fmu.c), Status::Error);
        assert_eq!(fmu.get_real("force.x").0, Status::Error);
        assert_eq!(fmu.setup(0.0, None), Status::Ok);
        assert_eq!(fmu.enter(), Status::Ok);
        assert_eq!(fmu.do_step(0.0, 0.01), Status::Error);
        fmu.assert_logged(&["fmi2DoStep: Illegal call sequence in state initializationMode"]);
        assert_eq!(fmi2Terminate(fmu.c), Status::Error);
        assert_eq!(fmi2GetRealStatus(fmu.c, 2, &mut x), Status::Error);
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

/// (needs the core) fmi2Reset returns to the freshly instantiated state, from every state
/// with an instance: the serialized state equals that of a fresh instance byte for byte, and
/// a rerun with the same parameters and inputs is bit-identical to the first run.
#[test]
fn reset_returns_to_the_fresh_state_and_a_rerun_is_bit_identical() {
    let fresh_bytes = Fmu::new("fresh").serialize_state();
    let run = |fmu: &Fmu| {
        for (n, v) in SMALL_MESH {
            assert_eq!(fmu.set_integer(n, v), Status::Ok);
        }
        assert_eq!(fmu.set_real("fill.height", 1.1), Status::Ok);
        assert_eq!(fmu.set_boolean("motion.velocityInputs", false), Status::Ok);
        fmu.initialize(Some(1.0));
        let mut trace = vec![fmu.output_bits()];
        trace.extend(run_lateral(fmu, 0.08, 0.0, 0.01, 6));
        trace
    };
    let fmu = Fmu::new("reset");
    let first = run(&fmu);
    // from stepComplete
    assert_eq!(fmu.reset(), Status::Ok);
    assert_eq!(fmu.serialize_state(), fresh_bytes, "reset from stepComplete = a fresh instance");
    assert_eq!(run(&fmu), first, "rerun after reset");
    // from terminated
    assert_eq!(unsafe { fmi2Terminate(fmu.c) }, Status::Ok);
    assert_eq!(fmu.reset(), Status::Ok);
    assert_eq!(fmu.serialize_state(), fresh_bytes, "from terminated");
    // from stepFailed
    assert_eq!(run(&fmu), first);
    assert_eq!(fmu.set_real("tank.y", JUMP), Status::Ok);
    assert_eq!(fmu.do_step(0.06, 0.01), Status::Discard);
    assert_eq!(fmu.reset(), Status::Ok);
    assert_eq!(fmu.serialize_state(), fresh_bytes, "from stepFailed");
    // from initialization mode with a refused NaN pending, and with input derivatives pending
    assert_eq!(fmu.set_real("tank.x", f64::NAN), Status::Error);
    assert_eq!(
        unsafe { fmi2SetRealInputDerivatives(fmu.c, &vr("tank.y"), 1, &1, &0.5) },
        Status::Ok
    );
    assert_eq!(fmu.setup(0.5, Some(2.0)), Status::Ok);
    assert_eq!(fmu.enter(), Status::Ok);
    assert_eq!(fmu.reset(), Status::Ok);
    assert_eq!(fmu.serialize_state(), fresh_bytes, "from initializationMode");
    assert_eq!(run(&fmu), first, "no refused value or derivative survives the reset");
    // a reset instance equals a fresh one also in its run
    assert_eq!(run(&Fmu::new("another")), first);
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

/// A caught panic is fmi2Fatal, logged with fmi2Fatal; afterwards *every* function on that
/// instance is refused with fmi2Error (none runs its body), fmi2FreeInstance works, and other
/// instances are unaffected. The panic is injected through the real guard (`with_instance`,
/// which every export uses); no test hook ships in the library.
#[test]
fn after_a_panic_the_instance_refuses_every_function_but_free() {
    let doomed = Fmu::initialized_small("doomed", None);
    let other = Fmu::initialized_small("bystander", None);
    let expected = run_lateral(&Fmu::initialized_small("alone", None), 0.05, 0.0, 0.01, 2);
    run_lateral(&doomed, 0.05, 0.0, 0.01, 1);
    let status =
        unsafe { with_instance(doomed.c, FmiFunction::DoStep, |_| panic!("injected failure")) };
    assert_eq!(status, Status::Fatal);
    doomed.assert_logged(&["fmi2DoStep: internal error (panic: injected failure)"]);
    assert!(
        recording_logger().is_none()
            || doomed.log.lock().unwrap().iter().any(|r| r.status == Status::Fatal.code())
    );
    let c = doomed.c;
    let (mut x, mut i, mut p) = (0.0f64, 0 as c_int, null::<c_char>());
    let mut state: FmuStatePointer = null_mut();
    let mut size = 0usize;
    let (r, o) = (vr("tank.y"), vr("force.y"));
    let bytes = other.serialize_state();
    let e = Status::Error;
    doomed.clear_log();
    unsafe {
        assert_eq!(fmi2SetDebugLogging(c, FMI2_TRUE, 0, null()), e);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), e);
        assert_eq!(fmi2EnterInitializationMode(c), e);
        assert_eq!(fmi2ExitInitializationMode(c), e);
        assert_eq!(fmi2Terminate(c), e);
        assert_eq!(fmi2Reset(c), e);
        assert_eq!(fmi2GetReal(c, &o, 1, &mut x), e);
        assert_eq!(fmi2GetInteger(c, &vr("solver.steps"), 1, &mut i), e);
        assert_eq!(fmi2GetBoolean(c, &vr("motion.velocityInputs"), 1, &mut i), e);
        assert_eq!(fmi2GetString(c, &vr("vtk.directory"), 1, &mut p), e);
        assert_eq!(fmi2SetReal(c, &r, 1, &0.0), e);
        assert_eq!(fmi2SetInteger(c, &vr("mesh.nx"), 1, &1), e);
        assert_eq!(fmi2SetBoolean(c, &vr("motion.velocityInputs"), 1, &0), e);
        assert_eq!(fmi2SetString(c, &vr("vtk.directory"), 1, &c"".as_ptr()), e);
        assert_eq!(fmi2GetFMUstate(c, &mut state), e);
        assert!(state.is_null());
        assert_eq!(fmi2DeSerializeFMUstate(c, bytes.as_ptr().cast(), bytes.len(), &mut state), e);
        assert!(state.is_null());
        let good_state = other.get_state();
        assert_eq!(fmi2SetFMUstate(c, good_state), e);
        assert_eq!(fmi2SerializedFMUstateSize(c, good_state, &mut size), e);
        assert_eq!(fmi2SerializeFMUstate(c, good_state, null_mut(), 0), e);
        let mut freed = good_state;
        assert_eq!(fmi2FreeFMUstate(c, &mut freed), e);
        assert_eq!(freed, good_state, "not freed through the fatal instance");
        other.free_state(good_state);
        assert_eq!(fmi2GetDirectionalDerivative(c, &o, 1, &r, 1, &1.0, &mut x), e);
        assert_eq!(fmi2SetRealInputDerivatives(c, &r, 1, &1, &0.0), e);
        assert_eq!(fmi2GetRealOutputDerivatives(c, &o, 1, &1, &mut x), e);
        assert_eq!(fmi2DoStep(c, 0.01, 0.01, 0), e);
        assert_eq!(fmi2CancelStep(c), e);
        assert_eq!(fmi2GetStatus(c, 0, &mut i), e);
        assert_eq!(fmi2GetRealStatus(c, 2, &mut x), e);
        assert_eq!(fmi2GetIntegerStatus(c, 0, &mut i), e);
        assert_eq!(fmi2GetBooleanStatus(c, 3, &mut i), e);
        assert_eq!(fmi2GetStringStatus(c, 1, &mut p), e);
    }
    let refusals = doomed
        .messages()
        .iter()
        .filter(|m| m.contains("Illegal call sequence in state fatal"))
        .count();
    assert!(recording_logger().is_none() || refusals == 30, "each refusal is logged: {refusals}");
    // the bystander continues as if nothing happened
    run_lateral(&other, 0.05, 0.0, 0.01, 2)
        .iter()
        .zip(&expected)
        .for_each(|(a, b)| assert_eq!(a, b));
    // drop: fmi2FreeInstance in the fatal state
}
