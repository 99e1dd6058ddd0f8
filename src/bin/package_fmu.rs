//! Packages `TankSlosh.fmu` (FMI 2.0 standard §2.3, "FMU distribution"):
//!
//! ```text
//! modelDescription.xml              the committed modelDescription/modelDescription.xml
//! binaries/linux64/TankSlosh.so     cargo's libtankslosh.so of the release build, renamed
//! binaries/win64/TankSlosh.dll      tankslosh.dll of the x86_64-pc-windows-gnu release build
//! documentation/index.html          generated from the variable table
//! ```
//!
//! Written to `<target dir>/fmu/TankSlosh.fmu`, where the target dir is `CARGO_TARGET_DIR` or
//! `target/` of the crate. Zip entries use `/` separators, Deflate (set explicitly), no zip64,
//! no symlinks, and a fixed timestamp (reproducible archives). Build the libraries first
//! (`cargo build --release --lib` and `cargo build --release --lib --target
//! x86_64-pc-windows-gnu`, or `scripts/build_fmu.sh` for all steps). `package-fmu
//! --linux64-only` leaves the win64 binary out.
//!
//! `package-fmu --write-model-description` instead regenerates
//! `modelDescription/modelDescription.xml` from `src/fmi/variables/table.rs`.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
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

/// The rustc target of the win64 binary (MinGW-w64 ABI: cross-links with Debian's mingw-w64).
const WINDOWS_TARGET: &str = "x86_64-pc-windows-gnu";

/// The newest glibc symbol version the library references (`GLIBC_2.34` gives `"2.34"`): the
/// oldest glibc that can load it. The version names a library needs are strings of its dynamic
/// string table (what `objdump -T` shows after each symbol); `GLIBC_PRIVATE` and other
/// non-numeric names are not versions.
fn glibc_required(library: &[u8]) -> Option<String> {
    const PREFIX: &[u8] = b"GLIBC_";
    let mut newest: Option<Vec<u32>> = None;
    for (start, window) in library.windows(PREFIX.len()).enumerate() {
        if window != PREFIX || (start > 0 && library[start - 1] != 0) {
            continue;
        }
        let rest = &library[start + PREFIX.len()..];
        let end = rest.iter().position(|&b| b == 0).unwrap_or(rest.len());
        let Ok(text) = std::str::from_utf8(&rest[..end]) else { continue };
        let version: Result<Vec<u32>, _> = text.split('.').map(str::parse::<u32>).collect();
        if let Ok(version) = version {
            newest = newest.max(Some(version));
        }
    }
    newest.map(|v| v.iter().map(u32::to_string).collect::<Vec<_>>().join("."))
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

fn read_library(path: &Path, build: &str) -> Result<Vec<u8>, String> {
    let library =
        fs::read(path).map_err(|e| format!("{}: {e} (build it first: {build})", path.display()))?;
    check_symbols(&library).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(library)
}

fn package(with_win64: bool) -> Result<PathBuf, String> {
    let target = target_dir()?;
    let library_path = target.join("release").join("libtankslosh.so");
    let library = read_library(&library_path, "cargo build --release --lib")?;
    let windows_library = if with_win64 {
        let path = target.join(WINDOWS_TARGET).join("release").join("tankslosh.dll");
        let build = format!("cargo build --release --lib --target {WINDOWS_TARGET}");
        Some(read_library(&path, &build)?)
    } else {
        None
    };

    let description_path = model_description_path();
    let description = fs::read_to_string(&description_path)
        .map_err(|e| format!("{}: {e}", description_path.display()))?;
    if description != model_description_xml() {
        return Err(format!(
            "{} is out of date with src/fmi/variables/table.rs: run `cargo run --bin package-fmu -- --write-model-description`",
            description_path.display()
        ));
    }
    let glibc = glibc_required(&library).map(|v| {
        format!(
            "the symbol versions of GNU libc (glibc) {v} (GLIBC_{v} is the newest it references)"
        )
    });
    let documentation = index_html(glibc.as_deref());

    let out_dir = target.join("fmu");
    fs::create_dir_all(&out_dir).map_err(|e| format!("{}: {e}", out_dir.display()))?;
    let fmu_path = out_dir.join(format!("{MODEL_IDENTIFIER}.fmu"));
    let partial_path = out_dir.join(format!("{MODEL_IDENTIFIER}.fmu.partial"));
    let mut binaries = vec![(format!("binaries/linux64/{MODEL_IDENTIFIER}.so"), library)];
    if let Some(dll) = windows_library {
        binaries.push((format!("binaries/win64/{MODEL_IDENTIFIER}.dll"), dll));
    }
    write_archive(&partial_path, description.as_bytes(), &binaries, documentation.as_bytes())?;
    fs::rename(&partial_path, &fmu_path).map_err(|e| format!("{}: {e}", fmu_path.display()))?;
    Ok(fmu_path)
}

/// Writes the archive: `binaries` are (path in the archive, bytes) of each platform's library.
fn write_archive(
    path: &Path,
    description: &[u8],
    binaries: &[(String, Vec<u8>)],
    documentation: &[u8],
) -> Result<(), String> {
    let file = fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut zip = ZipWriter::new(file);
    let options =
        SimpleFileOptions::default().large_file(false).last_modified_time(DateTime::default());
    // the binaries are stored, not deflated: importers such as fmpy unzip the FMU at every
    // simulation, and inflating the library is a large share of a short run's fixed cost;
    // "stored" and "deflated" are the two methods FMI allows
    let mut entries: Vec<(String, &[u8], u32, CompressionMethod)> =
        vec![("modelDescription.xml".to_string(), description, 0o644, CompressionMethod::Deflated)];
    for (name, bytes) in binaries {
        entries.push((name.clone(), bytes.as_slice(), 0o755, CompressionMethod::Stored));
    }
    entries.push((
        "documentation/index.html".to_string(),
        documentation,
        0o644,
        CompressionMethod::Deflated,
    ));
    for (name, bytes, mode, method) in entries {
        zip.start_file(name.as_str(), options.compression_method(method).unix_permissions(mode))
            .map_err(|e| format!("{name}: {e}"))?;
        zip.write_all(bytes).map_err(|e| format!("{name}: {e}"))?;
    }
    zip.finish().map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let write_description = args.iter().any(|a| a == "--write-model-description");
    let with_win64 = !args.iter().any(|a| a == "--linux64-only");
    let result = if write_description { write_model_description() } else { package(with_win64) };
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

#[cfg(test)]
mod tests {
    use super::glibc_required;

    #[test]
    fn glibc_required_is_the_newest_numeric_version_name() {
        let dynstr =
            b"\0libc.so.6\0GLIBC_2.2.5\0GLIBC_2.34\0GLIBC_PRIVATE\0GLIBC_2.3.4\0xGLIBC_9.9\0";
        assert_eq!(glibc_required(dynstr).as_deref(), Some("2.34"));
        assert_eq!(glibc_required(b"\0GLIBC_2.2.5\0GLIBC_2.2\0").as_deref(), Some("2.2.5"));
        assert_eq!(glibc_required(b"\0GLIBC_PRIVATE\0").as_deref(), None);
    }
}
