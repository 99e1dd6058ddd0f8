//! Getting and setting variables (§2.1.7) and input derivatives (§4.2.1): value references and types, stored values, non-finite and out-of-range values, fixed parameters, NULL arrays.

use super::support::*;
use std::ffi::{c_char, c_int, CString};
use std::ptr::{null, null_mut};
use tankslosh::fmi::exports::*;
use tankslosh::fmi::types::{FmuStatePointer, Status, FMI2_FALSE, FMI2_TRUE};
use tankslosh::fmi::variables::{Causality, VariableType, VARIABLES};

/// Unknown value references and wrong types, for every setter and getter, single and within
/// an array (the valid elements of the array are still processed).
#[test]
fn unknown_references_and_wrong_types_for_every_type() {
    let fmu = Fmu::small("types");
    assert_eq!(fmu.enter(), Status::Ok);
    let real_vr = vr("tank.y");
    let int_vr = vr("mesh.nx");
    let bool_vr = vr("motion.velocityInputs");
    let string_vr = vr("vtk.directory");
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
    assert_eq!(fmu.set_real("force.x", 1.0), Status::Error, "outputs cannot be set");
    fmu.assert_logged(&["force.x is an output"]);
    assert_eq!(fmu.exit(), Status::Ok, "the instance is intact: {:?}", fmu.messages());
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
    let real_inputs_and_parameters = VARIABLES
        .iter()
        .filter(|v| {
            v.variable_type == VariableType::Real
                && matches!(v.causality, Causality::Input | Causality::Parameter)
        })
        .count();
    assert!(real_inputs_and_parameters >= 12 + 22, "the 12 Real inputs and the Real parameters");
    assert_eq!(checked, 3 * real_inputs_and_parameters, "every Real input and parameter, 3 values");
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
        ("vtk.interval", R(0.0), "vtk.interval > 0"),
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
        ("vtk.pointsPerEdge", I(2), "vtk.pointsPerEdge in 3..16"),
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
    let parameters = VARIABLES.iter().filter(|v| v.causality == Causality::Parameter).count();
    let documented = 22 + 8 + 2 + 1; // Real, Integer, Boolean and String parameters of the README
    assert!(parameters >= documented, "the documented parameters at least");
    assert_eq!(count, parameters, "every parameter");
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

/// Every array function with a NULL array and a nonzero count: fmi2Error naming the argument,
/// no crash, and nothing changed; NULL with a zero count is fmi2OK. Also NULL out-pointers of
/// the state and status functions.
#[test]
fn null_arrays_with_nonzero_counts_are_refused_by_every_function() {
    let fmu = Fmu::small("nulls");
    assert_eq!(fmu.enter(), Status::Ok);
    let e = Status::Error;
    let (r, i, b, s) =
        (vr("tank.y"), vr("mesh.nx"), vr("motion.velocityInputs"), vr("vtk.directory"));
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

/// (needs the core) `fill.volumeFraction` against the exact volume: for fractions 0.05 … 0.95
/// of tanks with heads 0, 0.5 and 1.2 m, `liquid.mass` is within 0.5 % of ρ × fraction × tank
/// volume (πR²L + 4/3 πR²a), and `fill.heightUsed` reports the height the fraction gave
/// (`fill.height` itself when no fraction is set).
#[test]
fn fill_by_volume_fraction_gives_the_exact_mass() {
    let fmu = Fmu::new("height");
    fmu.initialize(None);
    assert_eq!(fmu.real("fill.heightUsed"), fmu.real("fill.height"));
    for head in [0.0, 0.5, 1.2] {
        let (r, l, rho) = (1.4, 12.0, 1000.0);
        let volume = std::f64::consts::PI * r * r * (l + 4.0 / 3.0 * head);
        for k in 0..10 {
            let fraction = 0.05 + 0.1 * k as f64;
            let fmu = Fmu::new(&format!("fill{k}"));
            assert_eq!(fmu.set_real("tank.headDepth", head), Status::Ok);
            assert_eq!(fmu.set_real("fill.volumeFraction", fraction), Status::Ok);
            fmu.initialize(None);
            let expected = rho * fraction * volume;
            let mass = fmu.real("liquid.mass");
            assert!(
                (mass / expected - 1.0).abs() < 0.005,
                "head {head} m, fraction {fraction}: mass {mass} kg, expected {expected} kg"
            );
            let height = fmu.real("fill.heightUsed");
            assert!(height > 0.0 && height < 2.0 * r, "head {head}, fraction {fraction}: {height}");
        }
    }
    let fmu = Fmu::new("bad");
    assert_eq!(fmu.set_real("fill.volumeFraction", 1.0), Status::Ok);
    assert_eq!(fmu.setup(0.0, None), Status::Ok);
    assert_eq!(fmu.enter(), Status::Ok);
    assert_eq!(fmu.exit(), Status::Error);
    fmu.assert_logged(&["fill.volumeFraction = 1 is not allowed"]);
}
