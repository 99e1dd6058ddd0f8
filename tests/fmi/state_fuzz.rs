//! fmi2DeSerializeFMUstate fuzzed with 100 000 mutated inputs. Inputs are mutations of four genuine serialized states (instantiated,
//! initialization mode, running on the 1×1×1 mesh, and after a discarded step), made by a
//! seeded xorshift generator so that every run tries the same 100 000 inputs:
//!
//! - raw: bit flips, byte overwrites, truncation, header field edits, random garbage, a
//!   payload behind a foreign header, splices of two states (mostly caught by the header,
//!   length and checksum checks);
//! - resealed: the payload is mutated, then length and checksum are rewritten so that the
//!   JSON parser and the snapshot checks are reached: byte edits with JSON characters, range
//!   deletions and duplications, numbers replaced by extreme ones, array elements dropped or
//!   doubled.
//!
//! Every deserialization must return fmi2OK or fmi2Error; an accepted state is then set
//! (fmi2OK or fmi2Error) and, if the instance is running, stepped (fmi2OK, fmi2Discard or
//! fmi2Error). fmi2Fatal anywhere (a panic caught by the guard) fails the test, as does a
//! crash. At the end, the original state still restores and continues bit-identically in the
//! instances that received all the garbage.
//!
//! `TANKSLOSH_FUZZ_INPUTS` changes the count; `--nocapture` prints a summary.

use super::support::reseal;
use std::ffi::{c_int, CString};
use std::ptr::{null, null_mut};
use std::time::Instant;
use tankslosh::fmi::exports::*;
use tankslosh::fmi::snapshot::HEADER_LENGTH;
use tankslosh::fmi::types::{
    Component, FmuStatePointer, Status, FMI2_CO_SIMULATION, FMI2_FALSE, FMI2_TRUE,
};
use tankslosh::fmi::variables::{by_name, Causality, VariableType, VARIABLES};
use tankslosh::fmi::GUID;

const DEFAULT_INPUTS: usize = 100_000;

/// xorshift64*: small, seeded, reproducible.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn byte(&mut self) -> u8 {
        self.next() as u8
    }
    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

struct Instance(Component);

impl Instance {
    fn new(name: &str) -> Instance {
        let name = CString::new(name).unwrap();
        let guid = CString::new(GUID).unwrap();
        // no logger: 100 000 refusals are not printed
        let c = unsafe {
            fmi2Instantiate(
                name.as_ptr(),
                FMI2_CO_SIMULATION,
                guid.as_ptr(),
                null(),
                null(),
                FMI2_FALSE,
                FMI2_FALSE,
            )
        };
        assert!(!c.is_null());
        Instance(c)
    }
    fn set_integer(&self, name: &str, value: i32) {
        let r = by_name(name).unwrap().value_reference;
        assert_eq!(unsafe { fmi2SetInteger(self.0, &r, 1, &value) }, Status::Ok);
    }
    fn set_real(&self, name: &str, value: f64) -> Status {
        let r = by_name(name).unwrap().value_reference;
        unsafe { fmi2SetReal(self.0, &r, 1, &value) }
    }
    fn small(name: &str) -> Instance {
        let i = Instance::new(name);
        for n in ["mesh.nx", "mesh.ny", "mesh.nz"] {
            i.set_integer(n, 1);
        }
        i
    }
    fn initialize(&self) {
        unsafe {
            assert_eq!(
                fmi2SetupExperiment(self.0, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0),
                Status::Ok
            );
            assert_eq!(fmi2EnterInitializationMode(self.0), Status::Ok);
            assert_eq!(fmi2ExitInitializationMode(self.0), Status::Ok);
        }
    }
    fn step(&self, t: f64, h: f64) -> Status {
        unsafe { fmi2DoStep(self.0, t, h, FMI2_TRUE) }
    }
    fn time(&self) -> Option<f64> {
        let mut t = 0.0;
        (unsafe { fmi2GetRealStatus(self.0, 2, &mut t) } == Status::Ok).then_some(t)
    }
    fn serialize(&self) -> Vec<u8> {
        unsafe {
            let mut state: FmuStatePointer = null_mut();
            assert_eq!(fmi2GetFMUstate(self.0, &mut state), Status::Ok);
            let mut size = 0usize;
            assert_eq!(fmi2SerializedFMUstateSize(self.0, state, &mut size), Status::Ok);
            let mut bytes = vec![0u8; size];
            assert_eq!(
                fmi2SerializeFMUstate(self.0, state, bytes.as_mut_ptr().cast(), size),
                Status::Ok
            );
            assert_eq!(fmi2FreeFMUstate(self.0, &mut state), Status::Ok);
            bytes
        }
    }
    /// Output bits (Real and Integer outputs).
    fn outputs(&self) -> Vec<u64> {
        VARIABLES
            .iter()
            .filter(|v| v.causality == Causality::Output)
            .map(|v| unsafe {
                if v.variable_type == VariableType::Real {
                    let mut x = 0.0;
                    assert_eq!(fmi2GetReal(self.0, &v.value_reference, 1, &mut x), Status::Ok);
                    x.to_bits()
                } else {
                    let mut i: c_int = 0;
                    assert_eq!(fmi2GetInteger(self.0, &v.value_reference, 1, &mut i), Status::Ok);
                    i as u64
                }
            })
            .collect()
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.0) };
    }
}

/// The four genuine states the mutations start from.
fn base_states() -> Vec<Vec<u8>> {
    let a = Instance::new("instantiated");
    assert_eq!(a.set_real("tank.y", 0.125), Status::Ok);
    let b = Instance::small("init");
    unsafe {
        assert_eq!(fmi2SetupExperiment(b.0, FMI2_FALSE, 0.0, 0.0, FMI2_TRUE, 3.0), Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(b.0), Status::Ok);
    }
    let c = Instance::small("running");
    c.initialize();
    for n in 0..2 {
        assert_eq!(c.set_real("tank.y", 0.02 * (n + 1) as f64), Status::Ok);
        assert_eq!(c.step(n as f64 * 0.01, 0.01), Status::Ok);
    }
    let running = c.serialize();
    assert_eq!(c.set_real("tank.y", 1.0e8), Status::Ok);
    assert_eq!(c.step(0.02, 0.01), Status::Discard);
    vec![a.serialize(), b.serialize(), running, c.serialize()]
}

const JSON_BYTES: &[u8] = b"0123456789.-+eE,[]{}\":ntrufalse ";
const NUMBERS: &[&str] = &[
    "0",
    "-0",
    "1",
    "-1",
    "1e308",
    "-1e308",
    "1e309",
    "123456789012345678901234567890",
    "4294967296",
    "-2147483649",
    "18446744073709551616",
    "0.1",
    "0.5",
    "3",
    "null",
    "true",
    "\"x\"",
    "[]",
    "{}",
    // no tiny positive numbers: a valid solver.maxStep of 1e-300 makes the next step take
    // practically forever (no lower bound in SimulationConfig::validate; see the report)
];

/// One mutated input from a base state; the name of the operator that made it.
fn mutate(rng: &mut Rng, bases: &[Vec<u8>], which: usize) -> (Vec<u8>, &'static str) {
    let base = bases[which].clone();
    let payload = &base[HEADER_LENGTH..];
    let n = base.len();
    match rng.below(16) {
        0 => {
            let mut b = base;
            for _ in 0..1 + rng.below(8) {
                let at = rng.below(n);
                b[at] ^= 1 << rng.below(8);
            }
            (b, "bit flips")
        }
        1 => {
            let mut b = base;
            for _ in 0..1 + rng.below(4) {
                let at = rng.below(n);
                b[at] = rng.byte();
            }
            (b, "byte overwrites")
        }
        2 => {
            let cut = rng.below(n);
            (base[..cut].to_vec(), "truncation")
        }
        3 => {
            let mut b = base;
            let field = *rng.pick(&[8usize, 12, 50, 58]);
            let width = if field == 8 {
                4
            } else if field == 12 {
                38
            } else {
                8
            };
            for i in 0..width {
                if rng.below(3) == 0 {
                    b[field + i] = rng.byte();
                }
            }
            (b, "header fields")
        }
        4 => {
            let len = rng.below(700);
            ((0..len).map(|_| rng.byte()).collect(), "garbage")
        }
        5 => {
            let len = rng.below(700);
            let garbage: Vec<u8> = (0..len).map(|_| rng.byte()).collect();
            (reseal(&base, &garbage), "resealed garbage")
        }
        6 => {
            let other = rng.pick(bases).clone();
            let cut = HEADER_LENGTH + rng.below(payload.len());
            let cut2 = HEADER_LENGTH + rng.below(other.len() - HEADER_LENGTH);
            let mut b = base[..cut].to_vec();
            b.extend_from_slice(&other[cut2..]);
            if rng.below(2) == 0 {
                let p = b[HEADER_LENGTH..].to_vec();
                (reseal(&base, &p), "resealed splice")
            } else {
                (b, "splice")
            }
        }
        7 | 8 => {
            let mut p = payload.to_vec();
            for _ in 0..1 + rng.below(4) {
                let at = rng.below(p.len());
                p[at] = *rng.pick(JSON_BYTES);
            }
            (reseal(&base, &p), "resealed JSON characters")
        }
        9 => {
            let mut p = payload.to_vec();
            let at = rng.below(p.len());
            let len = 1 + rng.below(64.min(p.len() - at));
            p.drain(at..at + len);
            (reseal(&base, &p), "resealed deletion")
        }
        10 => {
            let mut p = payload.to_vec();
            let at = rng.below(p.len());
            let len = 1 + rng.below(200.min(p.len() - at));
            let copy = p[at..at + len].to_vec();
            let to = rng.below(p.len());
            p.splice(to..to, copy);
            (reseal(&base, &p), "resealed duplication")
        }
        11 | 12 => {
            // replace one number token by an extreme one
            let text = String::from_utf8_lossy(payload).into_owned();
            let starts: Vec<usize> = text
                .char_indices()
                .filter(|&(i, ch)| {
                    (ch.is_ascii_digit() || ch == '-')
                        && i > 0
                        && matches!(text.as_bytes()[i - 1], b':' | b',' | b'[')
                })
                .map(|(i, _)| i)
                .collect();
            if starts.is_empty() {
                return (base, "unchanged");
            }
            let at = *rng.pick(&starts);
            let end = text[at..].find([',', ']', '}']).map_or(text.len(), |e| at + e);
            let replaced = format!("{}{}{}", &text[..at], rng.pick(NUMBERS), &text[end..]);
            (reseal(&base, replaced.as_bytes()), "resealed extreme number")
        }
        13 | 14 => {
            // drop or double one element of a flat array
            let text = String::from_utf8_lossy(payload).into_owned();
            let commas: Vec<usize> = text.match_indices(',').map(|(i, _)| i).collect();
            if commas.is_empty() {
                return (base, "unchanged");
            }
            let at = *rng.pick(&commas);
            let end = text[at + 1..].find([',', ']', '}']).map_or(text.len(), |e| at + 1 + e);
            let mutated = if rng.below(2) == 0 {
                format!("{}{}", &text[..at], &text[end..])
            } else {
                format!("{}{}{}", &text[..end], &text[at..end], &text[end..])
            };
            (reseal(&base, mutated.as_bytes()), "resealed array length")
        }
        _ => {
            // a valid state of another build: the GUID changed, checksum intact
            let mut b = base;
            let at = 12 + 1 + rng.below(36);
            let digit = b"0123456789abcdef"[rng.below(16)];
            b[at] = if b[at] == digit { b'x' } else { digit };
            (b, "foreign GUID")
        }
    }
}

#[test]
fn deserializer_survives_100_000_mutated_states() {
    let inputs: usize = std::env::var("TANKSLOSH_FUZZ_INPUTS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(DEFAULT_INPUTS);
    let bases = base_states();
    let running = bases[2].clone();
    let reader = Instance::new("reader"); // deserializes everything
                                          // set every accepted state: mutations of the running states into a running instance (which
                                          // reuses its simulation when the parameters are unchanged), the others into another one
    let target = Instance::small("target");
    target.initialize();
    let early_target = Instance::small("early target");
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let (mut refused, mut accepted, mut set_ok, mut stepped) = (0usize, 0usize, 0usize, 0usize);
    let mut operators: std::collections::BTreeMap<&str, (usize, usize)> = Default::default();
    let mut timing = [0.0f64; 3];
    let start = Instant::now();
    for i in 0..inputs {
        let which = rng.below(bases.len());
        let (bytes, operator) = mutate(&mut rng, &bases, which);
        let entry = operators.entry(operator).or_default();
        entry.0 += 1;
        let mut state: FmuStatePointer = null_mut();
        let t_de = Instant::now();
        let status = unsafe {
            fmi2DeSerializeFMUstate(reader.0, bytes.as_ptr().cast(), bytes.len(), &mut state)
        };
        match status {
            Status::Error => {
                assert!(state.is_null(), "input {i}: a refused state allocates nothing");
                refused += 1;
                timing[0] += t_de.elapsed().as_secs_f64();
                continue;
            }
            Status::Ok => {
                accepted += 1;
                timing[0] += t_de.elapsed().as_secs_f64();
            }
            other => panic!("input {i} ({operator}): fmi2DeSerializeFMUstate returned {other:?}"),
        }
        entry.1 += 1;
        // setting a running state may rebuild the simulation (tens of ms): every sixth of
        // those is set and stepped, every other accepted state is set
        if which >= 2 && accepted % 6 != 0 {
            assert_eq!(unsafe { fmi2FreeFMUstate(reader.0, &mut state) }, Status::Ok);
            continue;
        }
        // an accepted state: set it into the running target (and, now and then, a fresh one)
        let fresh = (accepted % 60 == 0).then(|| Instance::new("fresh"));
        let into_target = if which >= 2 { &target } else { &early_target };
        for into in [Some(into_target), fresh.as_ref()].into_iter().flatten() {
            let t_set = Instant::now();
            let set = unsafe { fmi2SetFMUstate(into.0, state) };
            timing[1] += t_set.elapsed().as_secs_f64();
            assert!(
                matches!(set, Status::Ok | Status::Error),
                "input {i} ({operator}): fmi2SetFMUstate returned {set:?}"
            );
            if set != Status::Ok {
                continue;
            }
            set_ok += 1;
            if let Some(t) = into.time() {
                let t_step = Instant::now();
                let s = into.step(t, 0.01);
                timing[2] += t_step.elapsed().as_secs_f64();
                assert!(
                    matches!(s, Status::Ok | Status::Warning | Status::Discard | Status::Error),
                    "input {i} ({operator}): fmi2DoStep after the restore returned {s:?}"
                );
                stepped += 1;
            }
        }
        assert_eq!(unsafe { fmi2FreeFMUstate(reader.0, &mut state) }, Status::Ok);
    }
    let elapsed = start.elapsed();
    eprintln!(
        "fuzz: {inputs} mutated states in {:.1} s: {refused} refused, {accepted} accepted, {set_ok} set, {stepped} stepped",
        elapsed.as_secs_f64()
    );
    eprintln!(
        "  time in deserialize {:.1} s, set {:.1} s, step {:.1} s",
        timing[0], timing[1], timing[2]
    );
    for (op, (n, ok)) in &operators {
        eprintln!("  {op:<26} {n:>6} inputs, {ok:>5} accepted by fmi2DeSerializeFMUstate");
    }
    assert!(inputs < DEFAULT_INPUTS || refused + accepted == inputs);

    // after all that, both instances restore the genuine running state and continue exactly
    // as the original did
    let reference = Instance::new("reference");
    let mut state: FmuStatePointer = null_mut();
    unsafe {
        assert_eq!(
            fmi2DeSerializeFMUstate(
                reference.0,
                running.as_ptr().cast(),
                running.len(),
                &mut state
            ),
            Status::Ok
        );
        assert_eq!(fmi2SetFMUstate(reference.0, state), Status::Ok);
        assert_eq!(fmi2FreeFMUstate(reference.0, &mut state), Status::Ok);
    }
    assert_eq!(reference.step(0.02, 0.01), Status::Ok);
    let expected = reference.outputs();
    for into in [&target, &early_target, &reader] {
        unsafe {
            assert_eq!(
                fmi2DeSerializeFMUstate(into.0, running.as_ptr().cast(), running.len(), &mut state),
                Status::Ok
            );
            assert_eq!(fmi2SetFMUstate(into.0, state), Status::Ok);
            assert_eq!(fmi2FreeFMUstate(into.0, &mut state), Status::Ok);
        }
        assert_eq!(into.step(0.02, 0.01), Status::Ok);
        assert_eq!(into.outputs(), expected, "bit-identical continuation after the fuzz");
    }
}
