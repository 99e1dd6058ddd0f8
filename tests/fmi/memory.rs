//! 1000 instantiate/run/free cycles in one process do not grow its resident memory. Resident
//! memory is per process and other tests running in parallel threads would make it noisy, so
//! the measuring test is `#[ignore]`d and run alone in a child process of this test binary by
//! [`resident_memory_is_measured_in_a_process_of_its_own`].
//!
//! Each cycle is a whole life of an instance on the 1×1×1 mesh: fmi2Instantiate (with a
//! logger), parameters, initialization, two steps, every value type read (fmi2GetString
//! keeps strings for the master), an FMU state got, serialized, deserialized, set and freed,
//! a refused NaN, and every tenth cycle a discarded step and a fmi2Reset; then
//! fmi2FreeInstance. A leak of any of these would grow the resident set linearly: the test
//! compares /proc/self/statm after a warm-up (allocator pools filled) and after 1000 more
//! cycles, with a tolerance far below what 1000 leaked states or instances would cost (a
//! running state on the 1×1×1 mesh serializes to ~11 kB and holds more in memory, an
//! instance more still: 1000 leaked states would be > 10 MiB).

use std::ffi::{c_char, c_int, c_void, CString};
use std::ptr::{null, null_mut};
use std::time::Instant;
use tankslosh::fmi::exports::*;
use tankslosh::fmi::types::{
    CallbackFunctions, FmuStatePointer, LoggerFunction, Status, FMI2_CO_SIMULATION, FMI2_FALSE,
    FMI2_TRUE,
};
use tankslosh::fmi::variables::by_name;
use tankslosh::fmi::GUID;

const WARM_UP: usize = 50;
const CYCLES: usize = 1000;
/// Allowed growth of the resident set over the 1000 measured cycles.
const TOLERANCE_BYTES: i64 = 2 << 20;

/// Counts logger calls (the environment is an AtomicUsize); see `support::record_log` for why a
/// six-argument definition receives the one variadic argument on these targets.
unsafe extern "C" fn count_log(
    env: *mut c_void,
    _: *const c_char,
    _: c_int,
    _: *const c_char,
    _: *const c_char,
    _: *const c_char,
) {
    // SAFETY: env is the test's counter, alive for the whole test.
    unsafe { &*(env as *const std::sync::atomic::AtomicUsize) }
        .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
}

type SixArgumentLogger = unsafe extern "C" fn(
    *mut c_void,
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const c_char,
);

fn resident_bytes() -> i64 {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("/proc/self/statm");
    let pages: i64 = statm.split_whitespace().nth(1).unwrap().parse().unwrap();
    // SAFETY: sysconf has no preconditions.
    pages * unsafe { libc::sysconf(libc::_SC_PAGESIZE) } as i64
}

fn vr(name: &str) -> u32 {
    by_name(name).unwrap().value_reference
}

/// One whole life of an instance.
fn cycle(n: usize, log_calls: &std::sync::atomic::AtomicUsize) {
    let logger =
        if cfg!(all(target_os = "linux", any(target_arch = "x86_64", target_arch = "aarch64"))) {
            // SAFETY: see count_log.
            Some(unsafe { std::mem::transmute::<SixArgumentLogger, LoggerFunction>(count_log) })
        } else {
            None
        };
    let callbacks = CallbackFunctions {
        logger,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: log_calls as *const _ as *mut c_void,
    };
    let name = CString::new(format!("cycle{n}")).unwrap();
    let guid = CString::new(GUID).unwrap();
    unsafe {
        let c = fmi2Instantiate(
            name.as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            null(),
            &callbacks,
            FMI2_FALSE,
            FMI2_FALSE,
        );
        assert!(!c.is_null());
        for m in ["mesh.nx", "mesh.ny", "mesh.nz"] {
            assert_eq!(fmi2SetInteger(c, &vr(m), 1, &1), Status::Ok);
        }
        assert_eq!(fmi2SetReal(c, &vr("tank.y"), 1, &f64::NAN), Status::Error, "a refusal, logged");
        assert_eq!(fmi2SetReal(c, &vr("tank.y"), 1, &0.0), Status::Ok);
        assert_eq!(fmi2SetupExperiment(c, FMI2_FALSE, 0.0, 0.0, FMI2_TRUE, 1.0), Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        for k in 0..2 {
            let t = k as f64 * 0.01;
            assert_eq!(fmi2SetReal(c, &vr("tank.y"), 1, &(0.01 * (k + 1) as f64)), Status::Ok);
            assert_eq!(fmi2DoStep(c, t, 0.01, FMI2_TRUE), Status::Ok);
        }
        let (mut x, mut i, mut b, mut s) = (0.0, 0 as c_int, 0 as c_int, null::<c_char>());
        assert_eq!(fmi2GetReal(c, &vr("force.y"), 1, &mut x), Status::Ok);
        assert!(x.is_finite());
        assert_eq!(fmi2GetInteger(c, &vr("solver.steps"), 1, &mut i), Status::Ok);
        assert_eq!(fmi2GetBoolean(c, &vr("motion.velocityInputs"), 1, &mut b), Status::Ok);
        assert_eq!(fmi2GetString(c, &vr("vtk.directory"), 1, &mut s), Status::Ok);
        // state: get, serialize, deserialize, set, free both
        let mut state: FmuStatePointer = null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut state), Status::Ok);
        let mut size = 0usize;
        assert_eq!(fmi2SerializedFMUstateSize(c, state, &mut size), Status::Ok);
        let mut bytes = vec![0u8; size];
        assert_eq!(fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr().cast(), size), Status::Ok);
        let mut copy: FmuStatePointer = null_mut();
        assert_eq!(fmi2DeSerializeFMUstate(c, bytes.as_ptr().cast(), size, &mut copy), Status::Ok);
        assert_eq!(fmi2SetFMUstate(c, copy), Status::Ok);
        assert_eq!(fmi2FreeFMUstate(c, &mut copy), Status::Ok);
        if n.is_multiple_of(10) {
            // a discarded step, a restore, a reset
            assert_eq!(fmi2SetReal(c, &vr("tank.y"), 1, &1.0e8), Status::Ok);
            assert_eq!(fmi2DoStep(c, 0.02, 0.01, FMI2_TRUE), Status::Discard);
            assert_eq!(fmi2SetFMUstate(c, state), Status::Ok);
            assert_eq!(fmi2Reset(c), Status::Ok);
        } else {
            assert_eq!(fmi2Terminate(c), Status::Ok);
        }
        // a corrupted state is refused (error path)
        bytes[size / 2] ^= 0x10;
        let mut bad: FmuStatePointer = null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(c, bytes.as_ptr().cast(), size, &mut bad),
            Status::Error
        );
        assert_eq!(fmi2FreeFMUstate(c, &mut state), Status::Ok);
        fmi2FreeInstance(c);
    }
}

/// The name of the measuring test, as the test harness filters it.
const MEASURING_TEST: &str =
    "memory::thousand_instantiate_run_free_cycles_do_not_grow_resident_memory";

/// Runs [`MEASURING_TEST`] in a child process of this test binary, alone.
#[test]
fn resident_memory_is_measured_in_a_process_of_its_own() {
    let exe = std::env::current_exe().expect("the test binary");
    let output = std::process::Command::new(exe)
        .args(["--ignored", "--exact", "--nocapture", "--test-threads=1", MEASURING_TEST])
        .output()
        .expect("the child test process starts");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(output.status.success(), "{text}");
    assert!(text.contains("1 passed"), "the measuring test ran: {text}");
}

#[test]
#[ignore = "measures its process's resident memory: run alone, by resident_memory_is_measured_in_a_process_of_its_own"]
fn thousand_instantiate_run_free_cycles_do_not_grow_resident_memory() {
    let log_calls = std::sync::atomic::AtomicUsize::new(0);
    for n in 0..WARM_UP {
        cycle(n, &log_calls);
    }
    let before = resident_bytes();
    let start = Instant::now();
    let mut middle = 0;
    for n in 0..CYCLES {
        cycle(WARM_UP + n, &log_calls);
        if n == CYCLES / 2 {
            middle = resident_bytes();
        }
    }
    let after = resident_bytes();
    let growth = after - before;
    eprintln!(
        "{CYCLES} cycles in {:.1} s: resident {:.2} MiB after {WARM_UP} warm-up cycles, {:.2} MiB after {} more, {:.2} MiB after {CYCLES}: growth {} kiB ({} logger calls)",
        start.elapsed().as_secs_f64(),
        before as f64 / 1048576.0,
        middle as f64 / 1048576.0,
        CYCLES / 2 + 1,
        after as f64 / 1048576.0,
        growth / 1024,
        log_calls.load(std::sync::atomic::Ordering::Relaxed),
    );
    assert!(
        log_calls.load(std::sync::atomic::Ordering::Relaxed) >= CYCLES,
        "the logger was called"
    );
    assert!(
        growth <= TOLERANCE_BYTES,
        "resident memory grew by {growth} bytes over {CYCLES} cycles"
    );
}
