//! A careless master: random call sequences with random arguments never crash the process nor end in a caught panic.

use super::support::*;
use proptest::prelude::*;
use std::ffi::{c_char, c_int, CString};
use std::ptr::{null, null_mut};
use tankslosh::fmi::exports::*;
use tankslosh::fmi::types::{FmuStatePointer, Status, FMI2_FALSE};
use tankslosh::fmi::variables::VARIABLES;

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
            // fmi2Warning: a guard or input check doubts the answer (random inputs do that)
            if matches!(call, Call::DoStep { .. }) && matches!(status, Status::Ok | Status::Warning) {
                ok_steps += 1;
            }
            if matches!(call, Call::DoStep { .. }) && status == Status::Discard {
                ok_steps += 1000;
            }
            prop_assert_ne!(status, Status::Fatal, "call {} {:?} was fatal: {:?}", n, call, master.fmu.messages());
            prop_assert_ne!(status, Status::Pending, "call {} {:?}: this FMU is synchronous", n, call);
        }
        if std::env::var_os("TANKSLOSH_RANDOM_STATS").is_some() {
            eprintln!("random case: {} calls, {} successful steps, {} discarded", calls.len(), ok_steps % 1000, ok_steps / 1000);
        }
        // after any sequence the instance can be reset and run again
        prop_assert_eq!(master.fmu.reset(), Status::Ok);
    }
}
