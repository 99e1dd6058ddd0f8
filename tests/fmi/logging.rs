//! The logger callback (§2.1.5): escaping, the component environment, categories.

use super::support::*;
use std::ffi::CString;
use std::ptr::null;
use tankslosh::fmi::exports::*;
use tankslosh::fmi::types::{Status, FMI2_FALSE, FMI2_TRUE};

#[test]
fn logger_escapes_hash_and_returns_environment() {
    let fmu = Fmu::new("hash#name");
    let category = CString::new("no#such").unwrap();
    let categories = [category.as_ptr()];
    assert_eq!(
        unsafe { fmi2SetDebugLogging(fmu.c, FMI2_TRUE, 1, categories.as_ptr()) },
        Status::Error
    );
    assert!(fmu.logged("no##such"), "{:?}", fmu.messages());
    let known = CString::new("logEvents").unwrap();
    let categories = [known.as_ptr()];
    assert_eq!(
        unsafe { fmi2SetDebugLogging(fmu.c, FMI2_TRUE, 1, categories.as_ptr()) },
        Status::Ok
    );
    assert_eq!(unsafe { fmi2SetDebugLogging(fmu.c, FMI2_FALSE, 0, null()) }, Status::Ok);
    // NULL category array with a nonzero count
    assert_eq!(unsafe { fmi2SetDebugLogging(fmu.c, FMI2_TRUE, 2, null()) }, Status::Error);
}
