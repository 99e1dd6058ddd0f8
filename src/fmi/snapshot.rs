//! FMU states (FMI 2.0 standard §2.1.8): the snapshot behind an `fmi2FMUstate` pointer, and
//! its serialized form for fmi2SerializeFMUstate / fmi2DeSerializeFMUstate.
//!
//! A snapshot holds no pointers: the FMI-layer mode, the times, every stored input and
//! parameter value, pending input derivatives, and, once initialized, the core's
//! [`SimulationState`]. It can therefore be restored into another instance or another process
//! (fmpy's `simulate_fmu(fmu_state=...)` deserializes into a fresh, merely instantiated
//! instance and steps it without initialization).
//!
//! # Serialized format (version 1)
//!
//! All integers little-endian:
//!
//! | offset | size | content                                                   |
//! |--------|------|-----------------------------------------------------------|
//! | 0      | 8    | magic `TSLOSHST`                                          |
//! | 8      | 4    | format version (u32) = 1                                  |
//! | 12     | 38   | the model GUID (ASCII, as in `modelDescription.xml`)      |
//! | 50     | 8    | payload length n (u64)                                    |
//! | 58     | 8    | FNV-1a 64 checksum of the payload (u64)                   |
//! | 66     | n    | payload: the [`FmuSnapshot`] as JSON (serde_json)         |
//!
//! JSON is a well-kept serde format whose float printing round-trips every f64 exactly, so a
//! restored state continues bit-identically. Truncated, corrupted or foreign bytes are refused
//! with a [`SnapshotError`], never a panic; a payload that parses is then checked against the
//! variable table ([`FmuSnapshot::check`]).

use super::state_machine::FmiState;
use super::variables::{Value, VARIABLES};
use super::GUID;
use crate::simulation::SimulationState;
use crate::tank::motion::POSE_CHANNELS;
use serde::{Deserialize, Serialize};
use std::fmt;

/// First bytes of a serialized TankSlosh FMU state.
pub const MAGIC: [u8; 8] = *b"TSLOSHST";
/// Version of the serialized format written by this build.
pub const FORMAT_VERSION: u32 = 1;
const GUID_LENGTH: usize = 38;
const _: () = assert!(GUID.len() == GUID_LENGTH, "the header reserves 38 bytes for the GUID");
/// Size of the header before the payload.
pub const HEADER_LENGTH: usize = 8 + 4 + GUID_LENGTH + 8 + 8;

/// Everything needed to continue an instance from where the snapshot was taken.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FmuSnapshot {
    /// The FMI-layer state at the time of the snapshot (never [`FmiState::Fatal`]).
    pub mode: FmiState,
    /// FMU time \[s\] (the last communication point reached).
    pub time: f64,
    /// `fmi2LastSuccessfulTime` \[s\].
    pub last_successful_time: f64,
    /// startTime of fmi2SetupExperiment \[s\].
    pub start_time: f64,
    /// stopTime of fmi2SetupExperiment, if defined \[s\].
    pub stop_time: Option<f64>,
    /// Stored input and parameter values in variable-table order (`None` for outputs).
    pub values: Vec<Option<Value>>,
    /// Input derivatives set for the next fmi2DoStep: `[order − 1][pose channel]`.
    pub input_derivatives: [[Option<f64>; POSE_CHANNELS]; 2],
    /// The simulation's dynamic state once initialized.
    pub simulation: Option<SimulationState>,
}

impl FmuSnapshot {
    /// Checks a snapshot (e.g. one just deserialized) against this build's variable table and
    /// the FMI rules: value count and types, finite times, a simulation state where the mode
    /// needs one.
    pub fn check(&self) -> Result<(), SnapshotError> {
        let invalid = |why: String| Err(SnapshotError::Invalid(why));
        if self.values.len() != VARIABLES.len() {
            return invalid(format!(
                "{} values, this FMU has {} variables",
                self.values.len(),
                VARIABLES.len()
            ));
        }
        for (variable, value) in VARIABLES.iter().zip(&self.values) {
            match (variable.causality, value) {
                (c, None) if c.is_computed() => {}
                (c, Some(_)) if c.is_computed() => {
                    return invalid(format!("a stored value for the computed {}", variable.name))
                }
                (_, None) => return invalid(format!("no value for {}", variable.name)),
                (_, Some(v)) => {
                    if v.variable_type() != variable.variable_type {
                        return invalid(format!(
                            "{} holds a value of the wrong type",
                            variable.name
                        ));
                    }
                    if let Value::Real(x) = v {
                        if !x.is_finite() {
                            return invalid(format!("{} = {x} is not finite", variable.name));
                        }
                    }
                }
            }
        }
        for (name, t) in [
            ("time", self.time),
            ("lastSuccessfulTime", self.last_successful_time),
            ("startTime", self.start_time),
        ] {
            if !t.is_finite() {
                return invalid(format!("{name} = {t} is not finite"));
            }
        }
        if let Some(stop) = self.stop_time {
            if !stop.is_finite() {
                return invalid(format!("stopTime = {stop} is not finite"));
            }
        }
        if self.input_derivatives.iter().flatten().flatten().any(|d| !d.is_finite()) {
            return invalid("a non-finite input derivative".to_string());
        }
        if let Some(simulation) = &self.simulation {
            // The core integrates from its own time to the FMU time + h: a state whose two
            // times disagree (possible only in crafted bytes) would make the next fmi2DoStep
            // integrate an arbitrary span (from t = -1e308: practically forever).
            if simulation.time.to_bits() != self.time.to_bits() {
                return invalid(format!(
                    "the simulation time {} s differs from the FMU time {} s",
                    simulation.time, self.time
                ));
            }
        }
        match self.mode {
            FmiState::Fatal => {
                return invalid("a snapshot of an instance in the fatal state".to_string())
            }
            FmiState::StepComplete | FmiState::StepFailed | FmiState::Terminated
                if self.simulation.is_none() =>
            {
                return invalid(format!("mode {} without a simulation state", self.mode))
            }
            _ => {}
        }
        Ok(())
    }
}

/// Why serialized bytes were refused.
#[derive(Clone, Debug, PartialEq)]
pub enum SnapshotError {
    /// Fewer bytes than a header.
    TooShort { length: usize },
    /// Not a TankSlosh FMU state.
    BadMagic,
    /// Written by a different format version.
    UnsupportedVersion(u32),
    /// Written by another FMU (GUID differs).
    ForeignGuid(String),
    /// The header's payload length does not match the bytes given.
    LengthMismatch { declared: u64, actual: usize },
    /// The payload's checksum does not match: corrupted bytes.
    ChecksumMismatch,
    /// The payload is not a snapshot.
    Payload(String),
    /// A snapshot that does not fit this FMU.
    Invalid(String),
}

impl fmt::Display for SnapshotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SnapshotError::TooShort { length } => {
                write!(f, "{length} bytes are too few for a serialized FMU state (header: {HEADER_LENGTH} bytes)")
            }
            SnapshotError::BadMagic => {
                f.write_str("the bytes are not a serialized TankSlosh FMU state (bad magic)")
            }
            SnapshotError::UnsupportedVersion(v) => {
                write!(f, "serialized FMU state format version {v} is not supported (this FMU reads version {FORMAT_VERSION})")
            }
            SnapshotError::ForeignGuid(g) => {
                write!(f, "the FMU state was serialized by another FMU (GUID {g}, expected {GUID})")
            }
            SnapshotError::LengthMismatch { declared, actual } => {
                write!(f, "the FMU state declares {declared} payload bytes but {actual} were given (truncated or padded)")
            }
            SnapshotError::ChecksumMismatch => {
                f.write_str("the serialized FMU state is corrupted (checksum mismatch)")
            }
            SnapshotError::Payload(why) => {
                write!(f, "the serialized FMU state cannot be read: {why}")
            }
            SnapshotError::Invalid(why) => write!(f, "the FMU state does not fit this FMU: {why}"),
        }
    }
}

impl std::error::Error for SnapshotError {}

/// FNV-1a, 64 bit, of a byte string.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    hash
}

/// Serializes a snapshot (header + JSON payload).
pub fn serialize(snapshot: &FmuSnapshot) -> Result<Vec<u8>, SnapshotError> {
    let payload =
        serde_json::to_vec(snapshot).map_err(|e| SnapshotError::Payload(e.to_string()))?;
    let mut bytes = Vec::with_capacity(HEADER_LENGTH + payload.len());
    bytes.extend_from_slice(&MAGIC);
    bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    bytes.extend_from_slice(GUID.as_bytes());
    bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    bytes.extend_from_slice(&fnv1a64(&payload).to_le_bytes());
    bytes.extend_from_slice(&payload);
    Ok(bytes)
}

fn read_u32(bytes: &[u8], at: usize) -> u32 {
    let mut b = [0u8; 4];
    b.copy_from_slice(&bytes[at..at + 4]);
    u32::from_le_bytes(b)
}

fn read_u64(bytes: &[u8], at: usize) -> u64 {
    let mut b = [0u8; 8];
    b.copy_from_slice(&bytes[at..at + 8]);
    u64::from_le_bytes(b)
}

/// Reads serialized bytes back into a checked snapshot.
pub fn deserialize(bytes: &[u8]) -> Result<FmuSnapshot, SnapshotError> {
    if bytes.len() < HEADER_LENGTH {
        return Err(SnapshotError::TooShort { length: bytes.len() });
    }
    if bytes[..8] != MAGIC {
        return Err(SnapshotError::BadMagic);
    }
    let version = read_u32(bytes, 8);
    if version != FORMAT_VERSION {
        return Err(SnapshotError::UnsupportedVersion(version));
    }
    let guid = &bytes[12..12 + GUID_LENGTH];
    if guid != GUID.as_bytes() {
        return Err(SnapshotError::ForeignGuid(String::from_utf8_lossy(guid).into_owned()));
    }
    let declared = read_u64(bytes, 12 + GUID_LENGTH);
    let checksum = read_u64(bytes, 20 + GUID_LENGTH);
    let payload = &bytes[HEADER_LENGTH..];
    if declared != payload.len() as u64 {
        return Err(SnapshotError::LengthMismatch { declared, actual: payload.len() });
    }
    if fnv1a64(payload) != checksum {
        return Err(SnapshotError::ChecksumMismatch);
    }
    let snapshot: FmuSnapshot =
        serde_json::from_slice(payload).map_err(|e| SnapshotError::Payload(e.to_string()))?;
    snapshot.check()?;
    Ok(snapshot)
}

/// Tag at the start of every live [`FmuStateBox`]: a cheap check that a pointer handed back by
/// the master is one of ours and not yet freed.
pub const STATE_BOX_TAG: u64 = 0x5453_4c4f_5348_5354; // "TSLOSHST"

/// What an `fmi2FMUstate` pointer points to.
#[repr(C)]
pub struct FmuStateBox {
    /// [`STATE_BOX_TAG`] while alive, 0 after fmi2FreeFMUstate.
    pub tag: u64,
    pub snapshot: FmuSnapshot,
}

impl FmuStateBox {
    /// A new box around a snapshot.
    pub fn new(snapshot: FmuSnapshot) -> Box<Self> {
        Box::new(FmuStateBox { tag: STATE_BOX_TAG, snapshot })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::variables::store::start_values;

    fn instantiated_snapshot() -> FmuSnapshot {
        FmuSnapshot {
            mode: FmiState::Instantiated,
            time: 0.0,
            last_successful_time: 0.0,
            start_time: 0.0,
            stop_time: Some(4.0),
            values: start_values(),
            input_derivatives: [[None; POSE_CHANNELS]; 2],
            simulation: None,
        }
    }

    #[test]
    fn fnv1a64_reference_values() {
        // Reference values of the FNV-1a 64-bit hash (Fowler, Noll, Vo test suite).
        assert_eq!(fnv1a64(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a64(b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x85944171f73967e8);
    }

    #[test]
    fn round_trip_and_header_rejections() {
        let snapshot = instantiated_snapshot();
        let bytes = serialize(&snapshot).unwrap();
        assert_eq!(deserialize(&bytes).unwrap(), snapshot);
        assert!(matches!(deserialize(&bytes[..10]), Err(SnapshotError::TooShort { .. })));
        assert!(matches!(
            deserialize(&bytes[..bytes.len() - 1]),
            Err(SnapshotError::LengthMismatch { .. })
        ));
        let mut b = bytes.clone();
        b[0] ^= 1;
        assert_eq!(deserialize(&b), Err(SnapshotError::BadMagic));
        let mut b = bytes.clone();
        b[8] = 7;
        assert_eq!(deserialize(&b), Err(SnapshotError::UnsupportedVersion(7)));
        let mut b = bytes.clone();
        b[14] ^= 0x20;
        assert!(matches!(deserialize(&b), Err(SnapshotError::ForeignGuid(_))));
        let mut b = bytes.clone();
        let last = b.len() - 2;
        b[last] ^= 0x55;
        assert_eq!(deserialize(&b), Err(SnapshotError::ChecksumMismatch));
    }

    proptest::proptest! {
        /// Every finite f64 survives serialization bit for bit (the bit-identical restore
        /// depends on it; serde_json needs its `float_roundtrip` feature for this).
        #[test]
        fn reals_round_trip_bit_exactly(bits in proptest::prelude::any::<u64>(), time in -1.0e6f64..1.0e6) {
            let x = f64::from_bits(bits);
            let x = if x.is_finite() { x } else { 0.1 + 0.2 };
            let mut snapshot = instantiated_snapshot();
            snapshot.values[0] = Some(Value::Real(x));
            snapshot.time = time;
            let back = deserialize(&serialize(&snapshot).unwrap()).unwrap();
            proptest::prop_assert_eq!(back.values[0].clone(), Some(Value::Real(x)));
            let Some(Value::Real(y)) = back.values[0] else { unreachable!() };
            proptest::prop_assert_eq!(y.to_bits(), x.to_bits());
            proptest::prop_assert_eq!(back.time.to_bits(), time.to_bits());
        }
    }

    #[test]
    fn hard_reals_round_trip_bit_exactly() {
        let hard = [
            f64::from_bits(1905485060856192440),
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
            0.1 + 0.2,
            f64::from_bits(0x000f_ffff_ffff_ffff),
            9007199254740992.0,
            -0.0,
            1e23,
        ];
        for x in hard {
            let mut snapshot = instantiated_snapshot();
            snapshot.values[1] = Some(Value::Real(x));
            let back = deserialize(&serialize(&snapshot).unwrap()).unwrap();
            let Some(Value::Real(y)) = back.values[1] else { panic!("not a Real") };
            assert_eq!(y.to_bits(), x.to_bits(), "{x:e}");
        }
    }

    #[test]
    fn checked_payload_rejects_wrong_value_types() {
        let mut snapshot = instantiated_snapshot();
        snapshot.values[0] = Some(Value::Integer(3));
        let bytes = serialize(&snapshot).unwrap();
        assert!(matches!(deserialize(&bytes), Err(SnapshotError::Invalid(_))));
        let mut snapshot = instantiated_snapshot();
        snapshot.mode = FmiState::StepComplete;
        assert!(matches!(
            deserialize(&serialize(&snapshot).unwrap()),
            Err(SnapshotError::Invalid(_))
        ));
    }
}
