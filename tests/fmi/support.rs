//! The in-process test master shared by the modules: a recording logger, an instance wrapper
//! with typed getters and setters, state helpers, the lateral-sine driver, and helpers for
//! serialized states and scratch directories.

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::Mutex;
use tankslosh::fmi::exports::*;
use tankslosh::fmi::snapshot::{fnv1a64, HEADER_LENGTH};
use tankslosh::fmi::types::{
    CallbackFunctions, Component, FmuStatePointer, LoggerFunction, Status, FMI2_CO_SIMULATION,
    FMI2_FALSE, FMI2_TRUE,
};
use tankslosh::fmi::variables::{by_name, Causality, Variable, VariableType, VARIABLES};
use tankslosh::fmi::GUID;

#[derive(Clone, Debug)]
pub struct LogRecord {
    pub instance: String,
    pub status: c_int,
    pub category: String,
    pub format: String,
    pub message: String,
}

pub type LogBook = Mutex<Vec<LogRecord>>;

pub fn c_text(p: *const c_char) -> String {
    if p.is_null() {
        "<NULL>".to_string()
    } else {
        // SAFETY: the FMU passes NUL-terminated strings.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// The logger, defined with the one variadic argument the FMU passes (`"%s"`, message); on
/// x86-64 System V and AArch64 Linux these arguments travel as in a non-variadic call.
pub unsafe extern "C" fn record_log(
    environment: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    format: *const c_char,
    message: *const c_char,
) {
    // SAFETY: the environment is the LogBook of the test's Fmu, alive while its instance is.
    let book = unsafe { &*(environment as *const LogBook) };
    book.lock().unwrap().push(LogRecord {
        instance: c_text(instance),
        status,
        category: c_text(category),
        format: c_text(format),
        message: c_text(message),
    });
}

pub type SixArgumentLogger = unsafe extern "C" fn(
    *mut c_void,
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const c_char,
);

pub fn recording_logger() -> Option<LoggerFunction> {
    if cfg!(all(target_os = "linux", any(target_arch = "x86_64", target_arch = "aarch64"))) {
        // SAFETY: see `record_log`.
        Some(unsafe { std::mem::transmute::<SixArgumentLogger, LoggerFunction>(record_log) })
    } else {
        None
    }
}

pub struct Fmu {
    pub c: Component,
    pub log: Box<LogBook>,
}

// The component is used by one thread at a time (moved, never shared).
unsafe impl Send for Fmu {}

pub fn vr(name: &str) -> u32 {
    by_name(name).unwrap_or_else(|| panic!("no variable {name}")).value_reference
}

pub const SMALL_MESH: [(&str, i32); 3] = [("mesh.nx", 1), ("mesh.ny", 1), ("mesh.nz", 1)];

impl Fmu {
    /// fmi2Instantiate with any GUID and type; the component may be NULL.
    pub fn try_new(name: &str, guid: &str, fmu_type: c_int) -> (Component, Box<LogBook>) {
        let log: Box<LogBook> = Box::new(Mutex::new(Vec::new()));
        let callbacks = CallbackFunctions {
            logger: recording_logger(),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: &*log as *const LogBook as *mut c_void,
        };
        let name = CString::new(name).unwrap();
        let guid = CString::new(guid).unwrap();
        let c = unsafe {
            fmi2Instantiate(
                name.as_ptr(),
                fmu_type,
                guid.as_ptr(),
                null(),
                &callbacks,
                FMI2_FALSE,
                FMI2_FALSE,
            )
        };
        (c, log)
    }

    /// A co-simulation instance with the FMU's GUID and default parameters.
    pub fn new(name: &str) -> Fmu {
        let (c, log) = Fmu::try_new(name, GUID, FMI2_CO_SIMULATION);
        assert!(!c.is_null(), "fmi2Instantiate failed: {:?}", log.lock().unwrap());
        Fmu { c, log }
    }

    /// A fresh instance with the 1×1×1 mesh.
    pub fn small(name: &str) -> Fmu {
        let fmu = Fmu::new(name);
        for (n, v) in SMALL_MESH {
            assert_eq!(fmu.set_integer(n, v), Status::Ok);
        }
        fmu
    }

    /// A default instance, set up and initialized (needs the core).
    pub fn initialized(name: &str, stop: Option<f64>) -> Fmu {
        let fmu = Fmu::new(name);
        fmu.initialize(stop);
        fmu
    }

    /// A small instance, set up and initialized (needs the core).
    pub fn initialized_small(name: &str, stop: Option<f64>) -> Fmu {
        let fmu = Fmu::small(name);
        fmu.initialize(stop);
        fmu
    }

    pub fn initialize(&self, stop: Option<f64>) {
        assert_eq!(self.setup(0.0, stop), Status::Ok);
        assert_eq!(self.enter(), Status::Ok);
        assert_eq!(self.exit(), Status::Ok, "{:?}", self.messages());
    }

    pub fn messages(&self) -> Vec<String> {
        self.log.lock().unwrap().iter().map(|r| r.message.clone()).collect()
    }

    pub fn clear_log(&self) {
        self.log.lock().unwrap().clear();
    }

    /// Whether a logged message contains all the needles (true where the log cannot be seen).
    /// Whether a logged message contains the needle (true where the log cannot be seen).
    pub fn logged(&self, needle: &str) -> bool {
        self.logged_all(&[needle])
    }

    pub fn logged_all(&self, needles: &[&str]) -> bool {
        recording_logger().is_none()
            || self.messages().iter().any(|m| needles.iter().all(|n| m.contains(n)))
    }

    pub fn assert_logged(&self, needles: &[&str]) {
        assert!(self.logged_all(needles), "no message with {needles:?} in {:#?}", self.messages());
    }

    pub fn set_real(&self, name: &str, value: f64) -> Status {
        unsafe { fmi2SetReal(self.c, &vr(name), 1, &value) }
    }
    pub fn set_integer(&self, name: &str, value: i32) -> Status {
        unsafe { fmi2SetInteger(self.c, &vr(name), 1, &value) }
    }
    pub fn set_boolean(&self, name: &str, value: bool) -> Status {
        let b = if value { FMI2_TRUE } else { FMI2_FALSE };
        unsafe { fmi2SetBoolean(self.c, &vr(name), 1, &b) }
    }
    pub fn string(&self, name: &str) -> String {
        let mut p: *const c_char = null();
        let s = unsafe { fmi2GetString(self.c, &vr(name), 1, &mut p) };
        assert_eq!(s, Status::Ok, "fmi2GetString({name}): {:?}", self.messages());
        c_text(p)
    }

    pub fn set_string(&self, name: &str, value: &str) -> Status {
        let text = CString::new(value).unwrap();
        unsafe { fmi2SetString(self.c, &vr(name), 1, &text.as_ptr()) }
    }
    pub fn get_real(&self, name: &str) -> (Status, f64) {
        let mut x = f64::NAN;
        let s = unsafe { fmi2GetReal(self.c, &vr(name), 1, &mut x) };
        (s, x)
    }
    pub fn real(&self, name: &str) -> f64 {
        let (s, x) = self.get_real(name);
        assert_eq!(s, Status::Ok, "fmi2GetReal({name}): {:?}", self.messages());
        x
    }
    pub fn integer(&self, name: &str) -> i32 {
        let mut i = -1;
        let s = unsafe { fmi2GetInteger(self.c, &vr(name), 1, &mut i) };
        assert_eq!(s, Status::Ok, "fmi2GetInteger({name}): {:?}", self.messages());
        i
    }
    pub fn setup(&self, start: f64, stop: Option<f64>) -> Status {
        unsafe {
            fmi2SetupExperiment(
                self.c,
                FMI2_FALSE,
                0.0,
                start,
                stop.is_some() as c_int,
                stop.unwrap_or(0.0),
            )
        }
    }
    pub fn enter(&self) -> Status {
        unsafe { fmi2EnterInitializationMode(self.c) }
    }
    pub fn exit(&self) -> Status {
        unsafe { fmi2ExitInitializationMode(self.c) }
    }
    pub fn do_step(&self, t: f64, h: f64) -> Status {
        unsafe { fmi2DoStep(self.c, t, h, FMI2_TRUE) }
    }
    pub fn reset(&self) -> Status {
        unsafe { fmi2Reset(self.c) }
    }
    pub fn last_successful_time(&self) -> f64 {
        let mut t = f64::NAN;
        assert_eq!(
            unsafe { fmi2GetRealStatus(self.c, 2, &mut t) },
            Status::Ok,
            "{:?}",
            self.messages()
        );
        t
    }

    /// Every Real and Integer output, as bits (for bit-identity checks).
    pub fn output_bits(&self) -> Vec<u64> {
        VARIABLES
            .iter()
            .filter(|v| v.causality == Causality::Output)
            .map(|v| match v.variable_type {
                VariableType::Real => self.real(v.name).to_bits(),
                _ => self.integer(v.name) as u64,
            })
            .collect()
    }

    pub fn get_state(&self) -> FmuStatePointer {
        let mut state: FmuStatePointer = null_mut();
        assert_eq!(
            unsafe { fmi2GetFMUstate(self.c, &mut state) },
            Status::Ok,
            "{:?}",
            self.messages()
        );
        state
    }

    pub fn free_state(&self, mut state: FmuStatePointer) {
        assert_eq!(unsafe { fmi2FreeFMUstate(self.c, &mut state) }, Status::Ok);
    }

    pub fn serialize_state(&self) -> Vec<u8> {
        let state = self.get_state();
        let mut size = 0usize;
        assert_eq!(unsafe { fmi2SerializedFMUstateSize(self.c, state, &mut size) }, Status::Ok);
        let mut bytes = vec![0u8; size];
        assert_eq!(
            unsafe { fmi2SerializeFMUstate(self.c, state, bytes.as_mut_ptr().cast(), size) },
            Status::Ok
        );
        self.free_state(state);
        bytes
    }

    /// Deserializes and sets a state; the statuses of both calls (Error for the second if the
    /// first failed).
    pub fn restore_serialized(&self, bytes: &[u8]) -> (Status, Status) {
        let mut state: FmuStatePointer = null_mut();
        let s1 = unsafe {
            fmi2DeSerializeFMUstate(self.c, bytes.as_ptr().cast(), bytes.len(), &mut state)
        };
        if s1 != Status::Ok {
            assert!(state.is_null(), "a refused deserialization allocates nothing");
            return (s1, Status::Error);
        }
        let s2 = unsafe { fmi2SetFMUstate(self.c, state) };
        self.free_state(state);
        (s1, s2)
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

/// A lateral input: tank.y = a sin(π t).
pub fn lateral(a: f64, t: f64) -> f64 {
    a * (std::f64::consts::PI * t).sin()
}

/// `steps` steps of h from t0 with the lateral input of amplitude a; output bits after each.
pub fn run_lateral(fmu: &Fmu, a: f64, t0: f64, h: f64, steps: usize) -> Vec<Vec<u64>> {
    (0..steps)
        .map(|n| {
            let t = t0 + n as f64 * h;
            assert_eq!(fmu.set_real("tank.y", lateral(a, t)), Status::Ok);
            assert_eq!(fmu.do_step(t, h), Status::Ok, "step at t = {t}: {:?}", fmu.messages());
            fmu.output_bits()
        })
        .collect()
}

/// Serialized-state bytes with `payload` behind the header of `bytes`, the length and checksum
/// rewritten so that the payload reaches the JSON parser and the snapshot checks.
pub fn reseal(bytes: &[u8], payload: &[u8]) -> Vec<u8> {
    let mut out = bytes[..HEADER_LENGTH].to_vec();
    out[50..58].copy_from_slice(&(payload.len() as u64).to_le_bytes());
    out[58..66].copy_from_slice(&fnv1a64(payload).to_le_bytes());
    out.extend_from_slice(payload);
    out
}

/// An empty scratch directory of this process (removed first if it exists).
pub fn scratch_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("tankslosh-fmi-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// The Real variables of one causality.
pub fn real_variables(causality: Causality) -> impl Iterator<Item = &'static Variable> {
    VARIABLES
        .iter()
        .filter(move |v| v.causality == causality && v.variable_type == VariableType::Real)
}

/// The parameters (fixed, set by the master).
pub fn parameters() -> impl Iterator<Item = &'static Variable> {
    VARIABLES.iter().filter(|v| v.causality == Causality::Parameter)
}

/// The non-finite Reals.
pub const NON_FINITE: [f64; 3] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];

/// A tank jump of 10 km in one 0.01 s step: Newton fails at the smallest internal step
/// (implicit integrator, 1×1×1 mesh).
pub const JUMP: f64 = 1.0e4;
/// A jump of 1e5 km: the state becomes non-finite (the core's NaN guard).
pub const HUGE_JUMP: f64 = 1.0e8;
