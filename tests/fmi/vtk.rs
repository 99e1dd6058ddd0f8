//! VTK output switched on through the FMI parameters: the String parameter, its checks, snapshots at the interval, I/O errors as warnings.

use super::support::*;
use std::ffi::c_char;
use std::ptr::null;
use tankslosh::fmi::exports::*;
use tankslosh::fmi::snapshot::HEADER_LENGTH;
use tankslosh::fmi::types::Status;

fn vtu_files(dir: &std::path::Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|d| d.flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect())
        .unwrap_or_default();
    names.sort();
    names
}

#[test]
fn output_directory_is_a_string_parameter() {
    let fmu = Fmu::new("strings");
    assert_eq!(
        fmu.set_string("vtk.directory", "before init"),
        Status::Ok,
        "settable when instantiated"
    );
    assert_eq!(fmu.setup(0.0, None), Status::Ok);
    assert_eq!(fmu.enter(), Status::Ok, "fmi2GetString is allowed from initialization mode on");
    assert_eq!(fmu.string("vtk.directory"), "before init");
    assert_eq!(fmu.set_string("vtk.directory", "some/dir ü"), Status::Ok);
    assert_eq!(fmu.string("vtk.directory"), "some/dir ü");
    // two at once, and the pointers of one call stay valid while reading them
    let refs = [vr("vtk.directory"), vr("vtk.directory")];
    let mut out = [null::<c_char>(); 2];
    assert_eq!(unsafe { fmi2GetString(fmu.c, refs.as_ptr(), 2, out.as_mut_ptr()) }, Status::Ok);
    assert_eq!(
        (c_text(out[0]), c_text(out[1])),
        ("some/dir ü".to_string(), "some/dir ü".to_string())
    );
    // a NULL string is refused, the value kept
    let strings: [*const c_char; 1] = [null()];
    assert_eq!(
        unsafe { fmi2SetString(fmu.c, &vr("vtk.directory"), 1, strings.as_ptr()) },
        Status::Error
    );
    assert!(fmu.logged("value[0]"));
    assert_eq!(fmu.string("vtk.directory"), "some/dir ü");
    // a String reference through the other getters is a type error
    let mut x = 0.0;
    assert_eq!(unsafe { fmi2GetReal(fmu.c, &vr("vtk.directory"), 1, &mut x) }, Status::Error);
    assert!(fmu.logged("vtk.directory of type String"));
    // fixed: refused after initialization
    assert_eq!(fmu.set_string("vtk.directory", ""), Status::Ok);
    assert_eq!(fmu.exit(), Status::Ok);
    assert_eq!(fmu.string("vtk.directory"), "", "empty: off");
    assert_eq!(fmu.set_string("vtk.directory", "late"), Status::Error);
    assert!(fmu.logged("fixed parameter"));
    // the parameters are part of a saved state
    let bytes = fmu.serialize_state();
    let text = String::from_utf8_lossy(&bytes[HEADER_LENGTH..]).into_owned();
    assert!(text.contains("\"String\":\"\""), "{}", &text[..200.min(text.len())]);
}

#[test]
fn output_interval_and_points_are_checked_at_initialization() {
    let fmu = Fmu::new("bad-interval");
    assert_eq!(fmu.set_real("vtk.interval", 0.0), Status::Ok);
    assert_eq!(fmu.enter(), Status::Ok);
    assert_eq!(fmu.exit(), Status::Error);
    assert!(fmu.logged("vtk.interval"), "{:?}", fmu.messages());
    assert_eq!(fmu.set_real("vtk.interval", 0.05), Status::Ok);
    assert_eq!(fmu.set_integer("vtk.pointsPerEdge", 2), Status::Ok);
    assert_eq!(fmu.exit(), Status::Error);
    assert!(fmu.logged("vtk.pointsPerEdge"));
    assert_eq!(fmu.set_integer("vtk.pointsPerEdge", 4), Status::Ok);
    assert_eq!(fmu.exit(), Status::Ok, "{:?}", fmu.messages());
}

/// (needs the core) snapshots at t0 and every interval, the collection rewritten each time,
/// the tank once; a rewind drops the later entries; nothing written with the directory empty.
#[test]
fn vtk_snapshots_are_written_every_interval() {
    let dir = scratch_dir("series");
    let fmu = Fmu::new("vtk");
    for (name, value) in [("mesh.nx", 1), ("mesh.ny", 1), ("mesh.nz", 1), ("vtk.pointsPerEdge", 3)]
    {
        assert_eq!(fmu.set_integer(name, value), Status::Ok);
    }
    assert_eq!(fmu.set_string("vtk.directory", dir.to_str().unwrap()), Status::Ok);
    assert_eq!(fmu.set_real("vtk.interval", 0.03), Status::Ok);
    assert_eq!(fmu.setup(0.0, None), Status::Ok);
    assert_eq!(fmu.enter(), Status::Ok);
    assert_eq!(fmu.exit(), Status::Ok, "{:?}", fmu.messages());
    assert_eq!(vtu_files(&dir), ["liquid.pvd", "liquid_000000.vtu", "tank.vtu"]);
    run_lateral(&fmu, 0.1, 0.0, 0.01, 4);
    let bytes = fmu.serialize_state(); // at t = 0.04
    run_lateral(&fmu, 0.1, 0.04, 0.01, 6); // to 0.10: snapshots at 0.03, 0.06, 0.09
    let pvd = std::fs::read_to_string(dir.join("liquid.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 4, "{pvd}");
    assert!(dir.join("liquid_000003.vtu").is_file());
    let snapshot = std::fs::read_to_string(dir.join("liquid_000003.vtu")).unwrap();
    assert!(snapshot.contains("NumberOfPoints=\"27\" NumberOfCells=\"8\""));
    assert!(
        snapshot.contains("Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">0.09"),
        "time of the 4th snapshot"
    );
    // rewind to 0.04: the collection keeps 0 and 0.03
    assert_eq!(fmu.restore_serialized(&bytes), (Status::Ok, Status::Ok));
    let pvd = std::fs::read_to_string(dir.join("liquid.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 2, "{pvd}");
    run_lateral(&fmu, 0.1, 0.04, 0.01, 2);
    assert_eq!(
        std::fs::read_to_string(dir.join("liquid.pvd")).unwrap().matches("<DataSet").count(),
        3
    );
    drop(fmu);
    let _ = std::fs::remove_dir_all(&dir);
}

/// (needs the core) an unwritable directory: one warning, the steps still succeed.
#[test]
fn vtk_output_errors_warn_once_and_never_fail_a_step() {
    let blocker = scratch_dir("blocker");
    std::fs::write(&blocker, b"a file, not a directory").unwrap();
    let fmu = Fmu::new("vtk-error");
    for (name, value) in [("mesh.nx", 1), ("mesh.ny", 1), ("mesh.nz", 1)] {
        assert_eq!(fmu.set_integer(name, value), Status::Ok);
    }
    assert_eq!(fmu.set_string("vtk.directory", blocker.join("sub").to_str().unwrap()), Status::Ok);
    assert_eq!(fmu.set_real("vtk.interval", 0.01), Status::Ok);
    assert_eq!(fmu.setup(0.0, None), Status::Ok);
    assert_eq!(fmu.enter(), Status::Ok);
    assert_eq!(fmu.exit(), Status::Ok, "an output error does not fail initialization");
    run_lateral(&fmu, 0.1, 0.0, 0.01, 3);
    let warnings =
        fmu.messages().iter().filter(|m| m.contains("cannot write the VTK output")).count();
    if recording_logger().is_some() {
        assert_eq!(warnings, 1, "{:?}", fmu.messages());
    }
    drop(fmu);
    let _ = std::fs::remove_file(&blocker);
}
