//! Packages `TankSlosh.fmu` (FMI 2.0 standard §2.3, "FMU distribution"):
//!
//! ```text
//! modelDescription.xml              the committed modelDescription/modelDescription.xml
//! binaries/linux64/TankSlosh.so     cargo's libtankslosh.so of the release build, renamed
//! documentation/index.html          generated from the variable table
//! ```
//!
//! Written to `<target dir>/fmu/TankSlosh.fmu`, where the target dir is `CARGO_TARGET_DIR` or
//! `target/` of the crate. Zip entries use `/` separators, Deflate (set explicitly), no zip64,
//! no symlinks, and a fixed timestamp (reproducible archives). Build the library first
//! (`cargo build --release --lib`, or `scripts/build_fmu.sh` for both steps).
//!
//! `package-fmu --write-model-description` instead regenerates
//! `modelDescription/modelDescription.xml` from `src/fmi/variables.rs`.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use tankslosh::fmi::description::model_description_xml;
use tankslosh::fmi::documentation::index_html;
use tankslosh::fmi::MODEL_IDENTIFIER;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// Every function an FMI 2.0 co-simulation binary must export (25 common + 9 co-simulation).
const REQUIRED_SYMBOLS: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn model_description_path() -> PathBuf {
    crate_dir().join("modelDescription").join("modelDescription.xml")
}

/// `CARGO_TARGET_DIR` (relative to the current directory, as cargo reads it) or `target/`.
fn target_dir() -> Result<PathBuf, String> {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(dir) if !dir.is_empty() => {
            let dir = PathBuf::from(dir);
            if dir.is_absolute() {
                Ok(dir)
            } else {
                let cwd = std::env::current_dir().map_err(|e| format!("current directory: {e}"))?;
                Ok(cwd.join(dir))
            }
        }
        _ => Ok(crate_dir().join("target")),
    }
}

/// The glibc version of this machine (the one the library was linked against), from `ldd`.
fn glibc_version() -> Option<String> {
    let out = Command::new("ldd").arg("--version").output().ok()?;
    let text = String::from_utf8_lossy(&out.stdout);
    let first = text.lines().next()?;
    let version = first.split_whitespace().last()?;
    Some(format!("GNU libc (glibc) {version}"))
}

/// Checks that the library names every required FMI function (they appear in its dynamic
/// symbol table's strings).
fn check_symbols(library: &[u8]) -> Result<(), String> {
    let missing: Vec<&str> = REQUIRED_SYMBOLS
        .iter()
        .copied()
        .filter(|name| {
            let mut needle = name.as_bytes().to_vec();
            needle.push(0);
            !library.windows(needle.len()).any(|w| w == needle.as_slice())
        })
        .collect();
    if missing.is_empty() {
        Ok(())
    } else {
        Err(format!("the library does not export {}", missing.join(", ")))
    }
}

fn write_model_description() -> Result<PathBuf, String> {
    let path = model_description_path();
    if let Some(dir) = path.parent() {
        fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    fs::write(&path, model_description_xml()).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}

fn package() -> Result<PathBuf, String> {
    let target = target_dir()?;
    let library_path = target.join("release").join("libtankslosh.so");
    let library = fs::read(&library_path).map_err(|e| {
        format!("{}: {e} (build it first: cargo build --release --lib)", library_path.display())
    })?;
    check_symbols(&library)?;

    let description_path = model_description_path();
    let description = fs::read_to_string(&description_path)
        .map_err(|e| format!("{}: {e}", description_path.display()))?;
    if description != model_description_xml() {
        return Err(format!(
            "{} is out of date with src/fmi/variables.rs: run `cargo run --bin package-fmu -- --write-model-description`",
            description_path.display()
        ));
    }
    let documentation = index_html(glibc_version().as_deref());

    let out_dir = target.join("fmu");
    fs::create_dir_all(&out_dir).map_err(|e| format!("{}: {e}", out_dir.display()))?;
    let fmu_path = out_dir.join(format!("{MODEL_IDENTIFIER}.fmu"));
    let partial_path = out_dir.join(format!("{MODEL_IDENTIFIER}.fmu.partial"));
    write_archive(&partial_path, description.as_bytes(), &library, documentation.as_bytes())?;
    fs::rename(&partial_path, &fmu_path).map_err(|e| format!("{}: {e}", fmu_path.display()))?;
    Ok(fmu_path)
}

fn write_archive(
    path: &Path,
    description: &[u8],
    library: &[u8],
    documentation: &[u8],
) -> Result<(), String> {
    let file = fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut zip = ZipWriter::new(file);
    let options =
        SimpleFileOptions::default().large_file(false).last_modified_time(DateTime::default());
    // the binary is stored, not deflated: importers such as fmpy unzip the FMU at every
    // simulation, and inflating the 1.3 MB library took 9 ms of each run (stored: see the
    // commit); "stored" and "deflated" are the two methods FMI allows
    let entries: [(String, &[u8], u32, CompressionMethod); 3] = [
        ("modelDescription.xml".to_string(), description, 0o644, CompressionMethod::Deflated),
        (
            format!("binaries/linux64/{MODEL_IDENTIFIER}.so"),
            library,
            0o755,
            CompressionMethod::Stored,
        ),
        ("documentation/index.html".to_string(), documentation, 0o644, CompressionMethod::Deflated),
    ];
    for (name, bytes, mode, method) in entries {
        zip.start_file(name.as_str(), options.compression_method(method).unix_permissions(mode))
            .map_err(|e| format!("{name}: {e}"))?;
        zip.write_all(bytes).map_err(|e| format!("{name}: {e}"))?;
    }
    zip.finish().map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(())
}

fn main() -> ExitCode {
    let write_description = std::env::args().skip(1).any(|a| a == "--write-model-description");
    let result = if write_description { write_model_description() } else { package() };
    match result {
        Ok(path) => {
            println!("{}", path.display());
            ExitCode::SUCCESS
        }
        Err(message) => {
            eprintln!("package-fmu: {message}");
            ExitCode::FAILURE
        }
    }
}
