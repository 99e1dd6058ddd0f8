//! Issue 7, "A robust FMU": the C API in process, driven as a hostile or careless master would
//! drive it. Each test proves one item of the issue and fails if that behaviour breaks:
//!
//! 1. bad values: every non-finite Real, every out-of-range parameter, every fixed parameter
//!    after initialization, NULL arrays for every array function;
//! 2. call sequences: communication-point tolerance, bad step sizes, a property test of random
//!    call sequences with random arguments (never a crash, never a caught panic);
//! 3. divergence: fmi2Discard, fmi2LastSuccessfulTime, the last good state kept, restore and
//!    retry; a caught panic is fmi2Fatal and the instance refuses every further call;
//! 4. FMU state: restore after a discard, initialized states fuzzed then stepped;
//! 5. eight instances on eight threads against the same runs one after another;
//! 6. fmi2Reset: a rerun is bit-identical, and the state equals a fresh instance's.
//!
//! The 100 000-input deserializer fuzz and the 1000-cycle memory test are in their own test
//! binaries (`fmi_state_fuzz.rs`, `fmi_memory.rs`): they must not share a process with other
//! tests (resident memory) or make this binary slow. Tests that need a running simulation use
//! the 1×1×1 mesh.

use proptest::prelude::*;
use std::ffi::{c_char, c_int, CString};
use std::ptr::{null, null_mut};
use tankslosh::fmi::exports::*;
use tankslosh::fmi::guard::with_instance;
use tankslosh::fmi::snapshot::{fnv1a64, HEADER_LENGTH};
use tankslosh::fmi::state_machine::FmiFunction;
use tankslosh::fmi::types::{FmuStatePointer, Status, FMI2_FALSE, FMI2_TRUE};
use tankslosh::fmi::variables::{Causality, Variable, VariableType, VARIABLES};

mod common;
use common::*;

fn real_variables(causality: Causality) -> impl Iterator<Item = &'static Variable> {
    VARIABLES
        .iter()
        .filter(move |v| v.causality == causality && v.variable_type == VariableType::Real)
}

fn parameters() -> impl Iterator<Item = &'static Variable> {
    VARIABLES.iter().filter(|v| v.causality == Causality::Parameter)
}

const NON_FINITE: [f64; 3] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];

// ------------------------------------------------------------------------------------------
// 1. Bad values
// ------------------------------------------------------------------------------------------

/// Every Real input and parameter, with NaN, +inf and −inf: fmi2SetReal returns fmi2Error
/// naming the variable and keeps the previous value, and fmi2ExitInitializationMode refuses
/// again naming it (for a master that ignored the status). Without the core.
#[test]
fn every_non_finite_real_input_and_parameter_is_refused_twice() {
    let mut checked = 0;
    for v in real_variables(Causality::Input).chain(real_variables(Causality::Parameter)) {
        for bad in NON_FINITE {
            let fmu = Fmu::small("nonfinite");
            let before = {
                assert_eq!(fmu.enter(), Status::Ok);
                fmu.real(v.name)
            };
            assert_eq!(fmu.set_real(v.name, bad), Status::Error, "{} = {bad}", v.name);
            fmu.assert_logged(&[&format!("{} = {bad} is not finite", v.name)]);
            assert_eq!(
                fmu.real(v.name).to_bits(),
                before.to_bits(),
                "{}: the previous value is kept",
                v.name
            );
            assert_eq!(fmu.exit(), Status::Error, "{} = {bad} ignored by the master", v.name);
            fmu.assert_logged(&[
                "fmi2ExitInitializationMode",
                &format!("{} was set to {bad}", v.name),
            ]);
            // a second exit is still refused (the refusal is remembered, not consumed)
            assert_eq!(fmu.exit(), Status::Error);
            checked += 1;
        }
    }
    assert_eq!(checked, 3 * (12 + 21), "12 Real inputs and 21 Real parameters");
}

/// (needs the core) After initialization, every Real input with NaN/±inf: fmi2SetReal refuses,
/// fmi2DoStep refuses again naming the variable, without moving time; a finite value
/// unblocks the steps. Parameters are refused as fixed whatever their value.
#[test]
fn every_non_finite_input_blocks_the_next_do_step_until_replaced() {
    let fmu = Fmu::initialized_small("nonfinite-step", None);
    let mut t = 0.0;
    let h = 0.01;
    for v in real_variables(Causality::Input) {
        for bad in NON_FINITE {
            fmu.clear_log();
            assert_eq!(fmu.set_real(v.name, bad), Status::Error, "{}", v.name);
            fmu.assert_logged(&[&format!("{} = {bad} is not finite", v.name)]);
            assert_eq!(fmu.do_step(t, h), Status::Error, "{} = {bad}", v.name);
            fmu.assert_logged(&["fmi2DoStep", &format!("{} was set to {bad}", v.name)]);
            assert_eq!(fmu.last_successful_time(), t, "a refused step does not move time");
        }
        // a finite value (the previous one) unblocks
        assert_eq!(fmu.set_real(v.name, 0.0), Status::Ok);
    }
    assert_eq!(fmu.do_step(t, h), Status::Ok, "{:?}", fmu.messages());
    t += h;
    for v in real_variables(Causality::Parameter) {
        assert_eq!(fmu.set_real(v.name, f64::NAN), Status::Error);
        fmu.assert_logged(&[&format!("{} is a fixed parameter", v.name)]);
    }
    assert_eq!(
        fmu.do_step(t, h),
        Status::Ok,
        "a refused parameter does not block: {:?}",
        fmu.messages()
    );
}

/// Out-of-range parameters: fmi2ExitInitializationMode returns fmi2Error with the variable,
/// its value and the allowed range; the instance stays in initialization mode. Without the
/// core (validation comes before meshing).
#[test]
fn out_of_range_parameters_are_refused_at_exit_with_the_allowed_range() {
    enum Bad {
        R(f64),
        I(i32),
    }
    use Bad::*;
    let cases: &[(&str, Bad, &str)] = &[
        ("fill.height", R(0.0), "0 < fill.height < 2.8"),
        ("fill.height", R(-0.5), "0 < fill.height < 2.8"),
        ("fill.height", R(2.8), "0 < fill.height < 2.8"),
        ("fill.height", R(3.5), "0 < fill.height < 2.8"),
        ("tank.radius", R(0.0), "tank.radius > 0"),
        ("tank.radius", R(-1.4), "tank.radius > 0"),
        ("tank.headDepth", R(-0.1), "tank.headDepth ≥ 0"),
        ("tank.length", R(-1.0), "tank.length ≥ 0"),
        ("liquid.density", R(0.0), "liquid.density > 0"),
        ("liquid.bulkModulus", R(0.0), "liquid.bulkModulus > 0"),
        ("liquid.bulkModulus", R(-2.0e9), "liquid.bulkModulus > 0"),
        ("liquid.viscosity", R(-1e-3), "liquid.viscosity ≥ 0"),
        ("liquid.shearStabilization", R(-1.0), "liquid.shearStabilization ≥ 0"),
        ("liquid.bulkViscosity", R(-1.0), "liquid.bulkViscosity ≥ 0"),
        ("contact.stiffness", R(0.0), "contact.stiffness > 0"),
        ("contact.stiffness", R(-1.0), "contact.stiffness > 0"),
        ("contact.damping", R(-1.0), "contact.damping ≥ 0"),
        ("contact.frictionSlipSpeed", R(0.0), "contact.frictionSlipSpeed > 0"),
        ("solver.maxStep", R(0.0), "1e-6 ≤ solver.maxStep ≤ 1"),
        ("solver.maxStep", R(1e-9), "1e-6 ≤ solver.maxStep ≤ 1"),
        ("solver.maxStep", R(1.5), "1e-6 ≤ solver.maxStep ≤ 1"),
        ("solver.rhoInfinity", R(1.5), "0 ≤ solver.rhoInfinity ≤ 1"),
        ("solver.newtonTolerance", R(1.0), "0 < solver.newtonTolerance < 1"),
        ("solver.explicitSafety", R(0.0), "0 < solver.explicitSafety ≤ 1"),
        ("gravity", R(-9.81), "gravity ≥ 0"),
        ("output.interval", R(0.0), "output.interval > 0"),
        ("mesh.nx", I(0), "an integer 1 ≤ mesh.nx ≤ 32"),
        ("mesh.nx", I(33), "an integer 1 ≤ mesh.nx ≤ 32"),
        ("mesh.ny", I(-1), "an integer 1 ≤ mesh.ny ≤ 32"),
        ("mesh.nz", I(i32::MIN), "an integer 1 ≤ mesh.nz ≤ 32"),
        ("mesh.nz", I(i32::MAX), "an integer 1 ≤ mesh.nz ≤ 32"),
        ("contact.pointsPerEdge", I(0), "1 ≤ contact.pointsPerEdge ≤ 8"),
        ("contact.pointsPerEdge", I(-3), "1 ≤ contact.pointsPerEdge ≤ 8"),
        ("solver.quadrature", I(5), "2 ≤ solver.quadrature ≤ 4"),
        ("solver.quadrature", I(-2), "2 ≤ solver.quadrature ≤ 4"),
        ("solver.method", I(0), "solver.method = 1 (explicit) or 2 (implicit)"),
        ("solver.volumetricRule", I(4), "solver.volumetricRule = 1"),
        ("output.pointsPerEdge", I(2), "output.pointsPerEdge in 3..16"),
    ];
    for (name, bad, range) in cases {
        let fmu = Fmu::small("range");
        let (status, shown) = match bad {
            R(x) => (fmu.set_real(name, *x), format!("{name} = {x} is not allowed")),
            I(i) => (fmu.set_integer(name, *i), format!("{name} = {i} is not allowed")),
        };
        assert_eq!(
            status,
            Status::Ok,
            "{name}: out-of-range values are stored, checked at initialization"
        );
        assert_eq!(fmu.enter(), Status::Ok);
        assert_eq!(fmu.exit(), Status::Error, "{name}");
        fmu.assert_logged(&["fmi2ExitInitializationMode", &shown, range]);
        // still in initialization mode (values readable, exit may be retried)
        assert_eq!(fmu.get_real("tank.y").0, Status::Ok, "{name}: still in initialization mode");
        assert_eq!(fmu.do_step(0.0, 0.01), Status::Error);
    }
    // the element-count product, with each count in range
    let fmu = Fmu::new("product");
    for (n, v) in [("mesh.nx", 32), ("mesh.ny", 32), ("mesh.nz", 5)] {
        assert_eq!(fmu.set_integer(n, v), Status::Ok);
    }
    assert_eq!(fmu.enter(), Status::Ok);
    assert_eq!(fmu.exit(), Status::Error);
    fmu.assert_logged(&["mesh.nx · mesh.ny · mesh.nz ≤ 4096 (is 5120)"]);
    // fill height bound follows the radius
    let fmu = Fmu::small("fill-vs-radius");
    assert_eq!(fmu.set_real("tank.radius", 0.5), Status::Ok);
    assert_eq!(fmu.enter(), Status::Ok);
    assert_eq!(fmu.exit(), Status::Error, "the default fill height 1.4 exceeds 2 × 0.5");
    fmu.assert_logged(&["0 < fill.height < 1 (= 2 tank.radius)"]);
}

/// (needs the core) Refusing a parameter at exit leaves the instance in initialization mode;
/// correcting it lets initialization succeed.
#[test]
fn a_corrected_parameter_initializes() {
    let fmu = Fmu::small("corrected");
    assert_eq!(fmu.set_real("liquid.bulkModulus", -1.0), Status::Ok);
    assert_eq!(fmu.setup(0.0, None), Status::Ok);
    assert_eq!(fmu.enter(), Status::Ok);
    assert_eq!(fmu.exit(), Status::Error);
    assert_eq!(fmu.set_real("liquid.bulkModulus", 2.0e9), Status::Ok);
    assert_eq!(fmu.exit(), Status::Ok, "{:?}", fmu.messages());
    assert_eq!(fmu.do_step(0.0, 0.01), Status::Ok);
}

/// (needs the core) Every parameter, of every type, is fixed after fmi2ExitInitializationMode:
/// fmi2Error naming it, the value unchanged; inputs stay settable.
#[test]
fn every_parameter_is_fixed_after_initialization() {
    let fmu = Fmu::initialized_small("fixed-all", None);
    let mut count = 0;
    for v in parameters() {
        let r = v.value_reference;
        let (status, unchanged) = unsafe {
            match v.variable_type {
                VariableType::Real => {
                    let before = fmu.real(v.name);
                    let s = fmi2SetReal(fmu.c, &r, 1, &(before + 1.0));
                    (s, fmu.real(v.name).to_bits() == before.to_bits())
                }
                VariableType::Integer => {
                    let before = fmu.integer(v.name);
                    let s = fmi2SetInteger(fmu.c, &r, 1, &(before + 1));
                    (s, fmu.integer(v.name) == before)
                }
                VariableType::Boolean => {
                    let mut before = -1;
                    assert_eq!(fmi2GetBoolean(fmu.c, &r, 1, &mut before), Status::Ok);
                    let s = fmi2SetBoolean(fmu.c, &r, 1, &(1 - before));
                    let mut after = -1;
                    assert_eq!(fmi2GetBoolean(fmu.c, &r, 1, &mut after), Status::Ok);
                    (s, after == before)
                }
                VariableType::String => {
                    let s = fmu.set_string(v.name, "late/dir");
                    let mut p: *const c_char = null();
                    assert_eq!(fmi2GetString(fmu.c, &r, 1, &mut p), Status::Ok);
                    (s, c_text(p).is_empty())
                }
            }
        };
        assert_eq!(status, Status::Error, "{} set after initialization", v.name);
        assert!(unchanged, "{}: the value is kept", v.name);
        fmu.assert_logged(&[&format!("{} is a fixed parameter", v.name)]);
        count += 1;
    }
    assert_eq!(count, 21 + 8 + 2 + 1);
    assert_eq!(fmu.set_real("tank.y", 0.01), Status::Ok, "inputs remain settable");
    assert_eq!(fmu.do_step(0.0, 0.01), Status::Ok);
    // still fixed after a step, and after fmi2Terminate setting is an illegal call
    assert_eq!(fmu.set_integer("mesh.nx", 2), Status::Error);
    assert_eq!(unsafe { fmi2Terminate(fmu.c) }, Status::Ok);
    assert_eq!(fmu.set_real("fill.height", 1.0), Status::Error);
    assert_eq!(
        fmu.set_real("tank.y", 0.0),
        Status::Error,
        "nothing is settable after fmi2Terminate"
    );
}

/// Unknown value references and wrong types, for every setter and getter, single and within
/// an array (the valid elements of the array are still processed).
#[test]
fn unknown_references_and_wrong_types_for_every_type() {
    let fmu = Fmu::small("types");
    assert_eq!(fmu.enter(), Status::Ok);
    let real_vr = vr("tank.y");
    let int_vr = vr("mesh.nx");
    let bool_vr = vr("motion.velocityInputs");
    let string_vr = vr("output.directory");
    let unknown = [0u32, 13, 999, 3000, u32::MAX];
    unsafe {
        for bad in unknown.iter().copied().chain([int_vr, bool_vr, string_vr]) {
            let mut x = 0.0;
            assert_eq!(fmi2SetReal(fmu.c, &bad, 1, &1.0), Status::Error, "Real vr {bad}");
            assert_eq!(fmi2GetReal(fmu.c, &bad, 1, &mut x), Status::Error, "Real vr {bad}");
        }
        for bad in unknown.iter().copied().chain([real_vr, bool_vr, string_vr]) {
            let mut i = 0;
            assert_eq!(fmi2SetInteger(fmu.c, &bad, 1, &1), Status::Error, "Integer vr {bad}");
            assert_eq!(fmi2GetInteger(fmu.c, &bad, 1, &mut i), Status::Error, "Integer vr {bad}");
        }
        for bad in unknown.iter().copied().chain([real_vr, int_vr, string_vr]) {
            let mut b = 0;
            assert_eq!(
                fmi2SetBoolean(fmu.c, &bad, 1, &FMI2_TRUE),
                Status::Error,
                "Boolean vr {bad}"
            );
            assert_eq!(fmi2GetBoolean(fmu.c, &bad, 1, &mut b), Status::Error, "Boolean vr {bad}");
        }
        let text = CString::new("x").unwrap();
        for bad in unknown.iter().copied().chain([real_vr, int_vr, bool_vr]) {
            let mut p: *const c_char = null();
            assert_eq!(
                fmi2SetString(fmu.c, &bad, 1, &text.as_ptr()),
                Status::Error,
                "String vr {bad}"
            );
            assert_eq!(fmi2GetString(fmu.c, &bad, 1, &mut p), Status::Error, "String vr {bad}");
        }
        fmu.assert_logged(&["unknown value reference 4294967295"]);
        fmu.assert_logged(&[
            "value reference 301 is motion.velocityInputs of type Boolean, not Integer",
        ]);
        // in an array, the good elements are set and the worst status returned
        let refs = [vr("tank.x"), 4242, vr("tank.z")];
        let values = [0.125, 1.0, -0.25];
        assert_eq!(fmi2SetReal(fmu.c, refs.as_ptr(), 3, values.as_ptr()), Status::Error);
        assert_eq!((fmu.real("tank.x"), fmu.real("tank.z")), (0.125, -0.25));
        let mut out = [7.0; 3];
        assert_eq!(fmi2GetReal(fmu.c, refs.as_ptr(), 3, out.as_mut_ptr()), Status::Error);
        assert_eq!((out[0], out[2]), (0.125, -0.25), "the known elements are read");
        // input derivatives: unknown vr
        assert_eq!(fmi2SetRealInputDerivatives(fmu.c, &4242, 1, &1, &0.0), Status::Error);
    }
    assert_eq!(fmu.exit(), Status::Ok, "the instance is intact: {:?}", fmu.messages());
}

/// Every array function with a NULL array and a nonzero count: fmi2Error naming the argument,
/// no crash, and nothing changed; NULL with a zero count is fmi2OK. Also NULL out-pointers of
/// the state and status functions.
#[test]
fn null_arrays_with_nonzero_counts_are_refused_by_every_function() {
    let fmu = Fmu::small("nulls");
    assert_eq!(fmu.enter(), Status::Ok);
    let e = Status::Error;
    let (r, i, b, s) =
        (vr("tank.y"), vr("mesh.nx"), vr("motion.velocityInputs"), vr("output.directory"));
    let (mut x, mut n, mut p) = (0.0f64, 0 as c_int, null::<c_char>());
    let text = CString::new("dir").unwrap();
    unsafe {
        // NULL vr, valid value
        assert_eq!(fmi2GetReal(fmu.c, null(), 1, &mut x), e);
        assert_eq!(fmi2GetInteger(fmu.c, null(), 1, &mut n), e);
        assert_eq!(fmi2GetBoolean(fmu.c, null(), 1, &mut n), e);
        assert_eq!(fmi2GetString(fmu.c, null(), 1, &mut p), e);
        assert_eq!(fmi2SetReal(fmu.c, null(), 1, &x), e);
        assert_eq!(fmi2SetInteger(fmu.c, null(), 1, &n), e);
        assert_eq!(fmi2SetBoolean(fmu.c, null(), 1, &n), e);
        assert_eq!(fmi2SetString(fmu.c, null(), 1, &text.as_ptr()), e);
        assert_eq!(fmi2SetRealInputDerivatives(fmu.c, null(), 1, &1, &0.0), e);
        fmu.assert_logged(&["fmi2SetRealInputDerivatives", "vr is NULL"]);
        // valid vr, NULL value
        assert_eq!(fmi2GetReal(fmu.c, &r, 1, null_mut()), e);
        assert_eq!(fmi2GetInteger(fmu.c, &i, 1, null_mut()), e);
        assert_eq!(fmi2GetBoolean(fmu.c, &b, 1, null_mut()), e);
        assert_eq!(fmi2GetString(fmu.c, &s, 1, null_mut()), e);
        assert_eq!(fmi2SetReal(fmu.c, &r, 1, null()), e);
        assert_eq!(fmi2SetInteger(fmu.c, &i, 1, null()), e);
        assert_eq!(fmi2SetBoolean(fmu.c, &b, 1, null()), e);
        assert_eq!(fmi2SetString(fmu.c, &s, 1, null()), e);
        fmu.assert_logged(&["fmi2SetString", "value is NULL"]);
        assert_eq!(fmi2SetRealInputDerivatives(fmu.c, &r, 1, null(), &0.0), e);
        assert_eq!(fmi2SetRealInputDerivatives(fmu.c, &r, 1, &1, null()), e);
        assert_eq!(fmi2SetDebugLogging(fmu.c, FMI2_TRUE, 3, null()), e);
        // a NULL string inside the categories
        let cats = [null::<c_char>()];
        assert_eq!(fmi2SetDebugLogging(fmu.c, FMI2_TRUE, 1, cats.as_ptr()), e);
        // zero counts with NULL arrays are fine
        assert_eq!(fmi2GetReal(fmu.c, null(), 0, null_mut()), Status::Ok);
        assert_eq!(fmi2SetInteger(fmu.c, null(), 0, null()), Status::Ok);
        assert_eq!(fmi2GetString(fmu.c, null(), 0, null_mut()), Status::Ok);
        assert_eq!(fmi2SetRealInputDerivatives(fmu.c, null(), 0, null(), null()), Status::Ok);
        assert_eq!(fmi2SetDebugLogging(fmu.c, FMI2_FALSE, 0, null()), Status::Ok);
        // an impossible count with a valid pointer is refused, not read past
        assert_eq!(fmi2SetReal(fmu.c, &r, usize::MAX, &x), e);
        // NULL out-pointers of the state functions
        assert_eq!(fmi2GetFMUstate(fmu.c, null_mut()), e);
        assert_eq!(fmi2FreeFMUstate(fmu.c, null_mut()), e);
        let state = fmu.get_state();
        assert_eq!(fmi2SerializedFMUstateSize(fmu.c, state, null_mut()), e);
        let mut size = 0usize;
        assert_eq!(fmi2SerializedFMUstateSize(fmu.c, state, &mut size), Status::Ok);
        assert_eq!(fmi2SerializeFMUstate(fmu.c, state, null_mut(), size), e);
        assert_eq!(fmi2SerializedFMUstateSize(fmu.c, null_mut(), &mut size), e);
        let mut other: FmuStatePointer = null_mut();
        assert_eq!(fmi2DeSerializeFMUstate(fmu.c, null(), 100, &mut other), e);
        assert!(other.is_null());
        let bytes = fmu.serialize_state();
        assert_eq!(
            fmi2DeSerializeFMUstate(fmu.c, bytes.as_ptr().cast(), bytes.len(), null_mut()),
            e
        );
        fmu.free_state(state);
        // the value is unchanged by all the refused calls
        assert_eq!(fmu.real("tank.y"), 0.0);
        assert_eq!(fmu.integer("mesh.nx"), 1);
    }
    assert_eq!(fmu.exit(), Status::Ok, "the instance is intact: {:?}", fmu.messages());
    unsafe {
        let (mut x, mut n, mut p) = (0.0f64, 0 as c_int, null::<c_char>());
        assert_eq!(fmi2GetStatus(fmu.c, 0, null_mut()), e);
        assert_eq!(fmi2GetRealStatus(fmu.c, 2, null_mut()), e);
        assert_eq!(fmi2GetIntegerStatus(fmu.c, 0, null_mut()), e);
        assert_eq!(fmi2GetBooleanStatus(fmu.c, 3, null_mut()), e);
        assert_eq!(fmi2GetStringStatus(fmu.c, 1, null_mut()), e);
        // unknown status kinds
        assert_eq!(fmi2GetRealStatus(fmu.c, 99, &mut x), e);
        assert_eq!(fmi2GetStatus(fmu.c, -1, &mut n), e);
        assert_eq!(fmi2GetStringStatus(fmu.c, 7, &mut p), e);
    }
}

// ------------------------------------------------------------------------------------------
// 2. Call sequence
// ------------------------------------------------------------------------------------------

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

// --- A property test of random call sequences -----------------------------------------------

/// One FMI call with its (random) arguments.
#[derive(Clone, Debug)]
enum Call {
    SetupExperiment { tolerance: Option<f64>, start: f64, stop: Option<f64> },
    Enter,
    Exit,
    Terminate,
    Reset,
    SetDebugLogging { on: bool, category: u8 },
    SetReal { refs: Vec<u32>, values: Vec<f64>, null_values: bool },
    SetInteger { refs: Vec<u32>, values: Vec<i32> },
    SetBoolean { refs: Vec<u32>, values: Vec<c_int> },
    SetString { refs: Vec<u32>, text: u8 },
    GetReal { refs: Vec<u32>, null_values: bool },
    GetInteger { refs: Vec<u32> },
    GetBoolean { refs: Vec<u32> },
    GetString { refs: Vec<u32> },
    SetInputDerivatives { vr: u32, order: i32, value: f64 },
    DoStep { t: TimeArg, h: f64 },
    GetState { slot: usize },
    SetState { slot: usize },
    FreeState { slot: usize },
    SerializeState { slot: usize },
    DeserializeState { slot: usize, mutation: Option<(usize, u8)>, cut: Option<usize> },
    GetStatus { function: u8, kind: c_int },
    CancelStep,
    DirectionalDerivative,
    OutputDerivatives,
}

/// The communication point of a random fmi2DoStep: the right one, or a wrong one.
#[derive(Clone, Debug)]
enum TimeArg {
    Current,
    CurrentPlus(f64),
    Absolute(f64),
}

const SLOTS: usize = 3;

fn any_vr() -> impl Strategy<Value = u32> {
    let known: Vec<u32> = VARIABLES.iter().map(|v| v.value_reference).collect();
    prop_oneof![
        8 => proptest::sample::select(known),
        1 => any::<u32>(),
        1 => Just(0u32),
    ]
}

fn any_real() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -0.2f64..0.2,
        2 => 0.5f64..2.0,
        1 => Just(0.0),
        1 => Just(-1.0),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(1.0e6),
        1 => Just(JUMP),
    ]
}

fn any_integer() -> impl Strategy<Value = i32> {
    prop_oneof![Just(-1), Just(0), Just(1), Just(2), Just(33), Just(i32::MAX), Just(i32::MIN)]
}

fn any_step() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => 1e-4f64..0.02,
        1 => Just(0.0),
        1 => Just(-0.01),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(1e-300),
    ]
}

fn any_call() -> impl Strategy<Value = Call> {
    let refs = || prop::collection::vec(any_vr(), 0..4);
    let slot = || 0..SLOTS;
    prop_oneof![
        1 => (prop::option::of(any_real()), any_real(), prop::option::of(any_real()))
            .prop_map(|(tolerance, start, stop)| Call::SetupExperiment { tolerance, start, stop }),
        3 => Just(Call::Enter),
        3 => Just(Call::Exit),
        1 => Just(Call::Terminate),
        1 => Just(Call::Reset),
        1 => (any::<bool>(), 0u8..8).prop_map(|(on, category)| Call::SetDebugLogging { on, category }),
        4 => (refs(), prop::collection::vec(any_real(), 0..4), prop::bool::weighted(0.05))
            .prop_map(|(refs, values, null_values)| Call::SetReal { refs, values, null_values }),
        2 => (refs(), prop::collection::vec(any_integer(), 0..4)).prop_map(|(refs, values)| Call::SetInteger { refs, values }),
        1 => (refs(), prop::collection::vec(-1 as c_int..3, 0..4)).prop_map(|(refs, values)| Call::SetBoolean { refs, values }),
        1 => (refs(), 0u8..4).prop_map(|(refs, text)| Call::SetString { refs, text }),
        2 => (refs(), prop::bool::weighted(0.05)).prop_map(|(refs, null_values)| Call::GetReal { refs, null_values }),
        1 => refs().prop_map(|refs| Call::GetInteger { refs }),
        1 => refs().prop_map(|refs| Call::GetBoolean { refs }),
        1 => refs().prop_map(|refs| Call::GetString { refs }),
        1 => (any_vr(), -1i32..4, any_real()).prop_map(|(vr, order, value)| Call::SetInputDerivatives { vr, order, value }),
        8 => (
            prop_oneof![
                6 => Just(TimeArg::Current),
                1 => (-1e-3f64..1e-3).prop_map(TimeArg::CurrentPlus),
                1 => any_real().prop_map(TimeArg::Absolute),
            ],
            any_step()
        )
            .prop_map(|(t, h)| Call::DoStep { t, h }),
        2 => slot().prop_map(|slot| Call::GetState { slot }),
        2 => slot().prop_map(|slot| Call::SetState { slot }),
        1 => slot().prop_map(|slot| Call::FreeState { slot }),
        1 => slot().prop_map(|slot| Call::SerializeState { slot }),
        2 => (slot(), prop::option::of((any::<usize>(), any::<u8>())), prop::option::of(any::<usize>()))
            .prop_map(|(slot, mutation, cut)| Call::DeserializeState { slot, mutation, cut }),
        1 => (0u8..5, -1 as c_int..5).prop_map(|(function, kind)| Call::GetStatus { function, kind }),
        1 => Just(Call::CancelStep),
        1 => Just(Call::DirectionalDerivative),
        1 => Just(Call::OutputDerivatives),
    ]
}

/// The master side of a random run: the instance, its FMU states, the last serialized bytes,
/// and the time it believes the FMU is at.
struct RandomMaster {
    fmu: Fmu,
    states: [FmuStatePointer; SLOTS],
    bytes: Option<Vec<u8>>,
}

impl RandomMaster {
    fn fmu_time(&self) -> f64 {
        let mut t = 0.0;
        // fmi2LastSuccessfulTime where it can be asked; else 0 (wrong times are part of the game)
        let _ = unsafe { fmi2GetRealStatus(self.fmu.c, 2, &mut t) };
        t
    }

    /// Performs one call; returns its status.
    fn perform(&mut self, call: &Call) -> Status {
        let c = self.fmu.c;
        let strings = [
            CString::new("").unwrap(),
            CString::new("/proc/tankslosh-forbidden/out").unwrap(),
            CString::new("/proc/tankslosh ü #1/x").unwrap(),
        ];
        let categories = [
            "logEvents",
            "logCalls",
            "logStatusError",
            "logStatusWarning",
            "logAll",
            "",
            "no#such",
            "logStatusFatal",
        ];
        unsafe {
            match call {
                Call::SetupExperiment { tolerance, start, stop } => fmi2SetupExperiment(
                    c,
                    tolerance.is_some() as c_int,
                    tolerance.unwrap_or(0.0),
                    *start,
                    stop.is_some() as c_int,
                    stop.unwrap_or(0.0),
                ),
                Call::Enter => fmi2EnterInitializationMode(c),
                Call::Exit => fmi2ExitInitializationMode(c),
                Call::Terminate => fmi2Terminate(c),
                Call::Reset => fmi2Reset(c),
                Call::SetDebugLogging { on, category } => {
                    let name = CString::new(categories[*category as usize]).unwrap();
                    let list = [name.as_ptr()];
                    fmi2SetDebugLogging(c, *on as c_int, 1, list.as_ptr())
                }
                Call::SetReal { refs, values, null_values } => {
                    let n = refs.len().min(values.len());
                    let v = if *null_values { null() } else { values.as_ptr() };
                    fmi2SetReal(c, refs.as_ptr(), n, v)
                }
                Call::SetInteger { refs, values } => {
                    fmi2SetInteger(c, refs.as_ptr(), refs.len().min(values.len()), values.as_ptr())
                }
                Call::SetBoolean { refs, values } => {
                    fmi2SetBoolean(c, refs.as_ptr(), refs.len().min(values.len()), values.as_ptr())
                }
                Call::SetString { refs, text } => {
                    let p: Vec<*const c_char> = refs
                        .iter()
                        .map(|_| if *text == 3 { null() } else { strings[*text as usize].as_ptr() })
                        .collect();
                    fmi2SetString(c, refs.as_ptr(), refs.len(), p.as_ptr())
                }
                Call::GetReal { refs, null_values } => {
                    let mut out = vec![0.0; refs.len()];
                    let p = if *null_values { null_mut() } else { out.as_mut_ptr() };
                    let s = fmi2GetReal(c, refs.as_ptr(), refs.len(), p);
                    if s == Status::Ok {
                        assert!(
                            out.iter().all(|x| x.is_finite()),
                            "fmi2GetReal returned non-finite values with fmi2OK: {out:?}"
                        );
                    }
                    s
                }
                Call::GetInteger { refs } => {
                    let mut out = vec![0; refs.len()];
                    fmi2GetInteger(c, refs.as_ptr(), refs.len(), out.as_mut_ptr())
                }
                Call::GetBoolean { refs } => {
                    let mut out = vec![0; refs.len()];
                    fmi2GetBoolean(c, refs.as_ptr(), refs.len(), out.as_mut_ptr())
                }
                Call::GetString { refs } => {
                    let mut out = vec![null::<c_char>(); refs.len()];
                    let s = fmi2GetString(c, refs.as_ptr(), refs.len(), out.as_mut_ptr());
                    for p in out {
                        let _ = c_text(p); // the returned pointers are readable
                    }
                    s
                }
                Call::SetInputDerivatives { vr, order, value } => {
                    fmi2SetRealInputDerivatives(c, vr, 1, order, value)
                }
                Call::DoStep { t, h } => {
                    let now = self.fmu_time();
                    let t = match t {
                        TimeArg::Current => now,
                        TimeArg::CurrentPlus(d) => now + d,
                        TimeArg::Absolute(x) => *x,
                    };
                    fmi2DoStep(c, t, *h, FMI2_FALSE)
                }
                Call::GetState { slot } => fmi2GetFMUstate(c, &mut self.states[*slot]),
                Call::SetState { slot } => fmi2SetFMUstate(c, self.states[*slot]),
                Call::FreeState { slot } => fmi2FreeFMUstate(c, &mut self.states[*slot]),
                Call::SerializeState { slot } => {
                    let mut size = 0usize;
                    let s = fmi2SerializedFMUstateSize(c, self.states[*slot], &mut size);
                    if s != Status::Ok {
                        return s;
                    }
                    let mut bytes = vec![0u8; size];
                    let s = fmi2SerializeFMUstate(
                        c,
                        self.states[*slot],
                        bytes.as_mut_ptr().cast(),
                        size,
                    );
                    if s == Status::Ok {
                        self.bytes = Some(bytes);
                    }
                    s
                }
                Call::DeserializeState { slot, mutation, cut } => {
                    let mut bytes = self.bytes.clone().unwrap_or_default();
                    if let (Some((at, value)), false) = (mutation, bytes.is_empty()) {
                        let n = bytes.len();
                        bytes[at % n] = *value;
                    }
                    if let Some(cut) = cut {
                        bytes.truncate(cut % (bytes.len() + 1));
                    }
                    fmi2DeSerializeFMUstate(
                        c,
                        bytes.as_ptr().cast(),
                        bytes.len(),
                        &mut self.states[*slot],
                    )
                }
                Call::GetStatus { function, kind } => {
                    let (mut i, mut x, mut p) = (0 as c_int, 0.0, null::<c_char>());
                    match function {
                        0 => fmi2GetStatus(c, *kind, &mut i),
                        1 => fmi2GetRealStatus(c, *kind, &mut x),
                        2 => fmi2GetIntegerStatus(c, *kind, &mut i),
                        3 => fmi2GetBooleanStatus(c, *kind, &mut i),
                        _ => fmi2GetStringStatus(c, *kind, &mut p),
                    }
                }
                Call::CancelStep => fmi2CancelStep(c),
                Call::DirectionalDerivative => {
                    let (v, mut x) = (vr("force.x"), 0.0);
                    fmi2GetDirectionalDerivative(c, &v, 1, &v, 1, &1.0, &mut x)
                }
                Call::OutputDerivatives => {
                    let (v, mut x) = (vr("force.x"), 0.0);
                    fmi2GetRealOutputDerivatives(c, &v, 1, &1, &mut x)
                }
            }
        }
    }
}

impl Drop for RandomMaster {
    fn drop(&mut self) {
        for slot in &mut self.states {
            // may fail if the instance is fatal: then the state leaks with it (test only)
            let _ = unsafe { fmi2FreeFMUstate(self.fmu.c, slot) };
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        // PROPTEST_CASES overrides (e.g. 1000 for a longer hunt); each case ≤ 40 calls
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(96),
        max_shrink_iters: 200,
        .. ProptestConfig::default()
    })]

    /// Random sequences of FMI calls with random arguments, on the small mesh: every call
    /// returns a valid fmi2Status and never fmi2Fatal (a caught panic), fmi2OK reads are
    /// finite, and the process survives. The FMI layer's own catch_unwind would turn a panic
    /// into fmi2Fatal: this test fails on that too, so it finds panics the guard hides.
    #[test]
    fn random_call_sequences_never_crash(initialized in prop::bool::weighted(0.6), calls in prop::collection::vec(any_call(), 1..40)) {
        let mut master = RandomMaster { fmu: Fmu::small("random"), states: [null_mut(); SLOTS], bytes: None };
        if initialized {
            // most cases start from a running instance, so that the random calls reach the core
            master.fmu.initialize(None);
        }
        let mut ok_steps = 0;
        for (n, call) in calls.iter().enumerate() {
            let status = master.perform(call);
            if matches!(call, Call::DoStep { .. }) && status == Status::Ok {
                ok_steps += 1;
            }
            if matches!(call, Call::DoStep { .. }) && status == Status::Discard {
                ok_steps += 1000;
            }
            let code = status.code();
            prop_assert!((0..=5).contains(&code), "call {n} {call:?}: invalid status code {code}");
            prop_assert_ne!(status, Status::Fatal, "call {} {:?} was fatal: {:?}", n, call, master.fmu.messages());
            prop_assert_ne!(status, Status::Pending, "call {} {:?}: this FMU is synchronous", n, call);
            prop_assert_ne!(status, Status::Warning, "call {} {:?}", n, call);
        }
        if std::env::var_os("TANKSLOSH_RANDOM_STATS").is_some() {
            eprintln!("random case: {} calls, {} successful steps, {} discarded", calls.len(), ok_steps % 1000, ok_steps / 1000);
        }
        // after any sequence the instance can be reset and run again
        prop_assert_eq!(master.fmu.reset(), Status::Ok);
    }
}

// ------------------------------------------------------------------------------------------
// 3. Divergence and panics
// ------------------------------------------------------------------------------------------

/// A tank jump of 10 km in one 0.01 s step: Newton fails at the smallest internal step
/// (implicit integrator, 1×1×1 mesh; found by trying 10 m … 1e8 m).
const JUMP: f64 = 1.0e4;
/// A jump of 1e5 km: the state becomes non-finite (the core's NaN guard).
const HUGE_JUMP: f64 = 1.0e8;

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
        assert_eq!(fmi2GetString(c, &vr("output.directory"), 1, &mut p), e);
        assert_eq!(fmi2SetReal(c, &r, 1, &0.0), e);
        assert_eq!(fmi2SetInteger(c, &vr("mesh.nx"), 1, &1), e);
        assert_eq!(fmi2SetBoolean(c, &vr("motion.velocityInputs"), 1, &0), e);
        assert_eq!(fmi2SetString(c, &vr("output.directory"), 1, &c"".as_ptr()), e);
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

// ------------------------------------------------------------------------------------------
// 4. FMU state
// ------------------------------------------------------------------------------------------

/// Rewrites the header of a payload so that it passes the length and checksum checks.
fn reseal(bytes: &[u8], payload: &[u8]) -> Vec<u8> {
    let mut out = bytes[..HEADER_LENGTH].to_vec();
    out[50..58].copy_from_slice(&(payload.len() as u64).to_le_bytes());
    out[58..66].copy_from_slice(&fnv1a64(payload).to_le_bytes());
    out.extend_from_slice(payload);
    out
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

// ------------------------------------------------------------------------------------------
// 5. Many instances
// ------------------------------------------------------------------------------------------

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

// ------------------------------------------------------------------------------------------
// 6. fmi2Reset
// ------------------------------------------------------------------------------------------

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

/// The FMI functions' statuses over the C ABI: a Status is a C int 0…5.
#[test]
fn status_is_a_c_int() {
    assert_eq!(std::mem::size_of::<Status>(), std::mem::size_of::<c_int>());
    for (s, code) in [
        (Status::Ok, 0),
        (Status::Warning, 1),
        (Status::Discard, 2),
        (Status::Error, 3),
        (Status::Fatal, 4),
        (Status::Pending, 5),
    ] {
        assert_eq!(s.code(), code);
    }
}

// ------------------------------------------------------------------------------------------
// Regression tests of the bugs found while writing these tests
// ------------------------------------------------------------------------------------------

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
