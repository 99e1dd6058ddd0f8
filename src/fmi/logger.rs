//! Messages to the master's logger (FMI 2.0 standard §2.1.5, `fmi2CallbackLogger`, and §2.1.4
//! on `fmi2SetDebugLogging` and log categories).
//!
//! - The logger is C-variadic and every importer printf-formats `message`: it is always called
//!   with the format `"%s"` and the text as the single argument.
//! - `#` is the escape character of FMI messages (`#r1365#` names a variable): a literal `#` is
//!   written `##`.
//! - Messages are cut to [`MAX_MESSAGE_CHARS`] characters (some masters use fixed buffers).
//! - `componentEnvironment` is passed back unchanged.
//!
//! Which messages are sent: errors, fatal errors, discards (with their reason) and warnings
//! always, since the standard expects the logger to have been called before such a status is
//! returned and a warning says that an answer is doubtful; events (`logEvents`:
//! initialization done, state restored, reset) while debug logging is on. The per-call trace
//! (`logCalls`) only when it is asked for by name with fmi2SetDebugLogging: "loggingOn" and
//! fmi2SetDebugLogging with no categories switch on the *default* categories, every one but
//! `logCalls` (a deviation from §2.1.5, where no categories means all: a trace of every call
//! is thousands of lines per run and drowns the few that matter).

use super::types::{ComponentEnvironment, LoggerFunction, Status};
use std::ffi::{c_char, CString};

/// Longest message text sent to the logger, in characters.
pub const MAX_MESSAGE_CHARS: usize = 1000;

/// Log categories of this FMU (declared in `modelDescription.xml` `LogCategories`).
pub static LOG_CATEGORIES: [(&str, &str); 6] = [
    ("logStatusWarning", "Messages with status fmi2Warning"),
    ("logStatusDiscard", "Messages with status fmi2Discard (a step that could not be completed)"),
    ("logStatusError", "Messages with status fmi2Error (refused calls, invalid values)"),
    ("logStatusFatal", "Messages with status fmi2Fatal (internal failures)"),
    ("logEvents", "Lifecycle: initialization, state save/restore, reset"),
    ("logCalls", "Every call of the FMI API with its arguments (verbose)"),
];

/// The categories "debug logging on" enables: all but the per-call trace `logCalls`.
pub const DEFAULT_CATEGORIES: [&str; 5] =
    ["logStatusWarning", "logStatusDiscard", "logStatusError", "logStatusFatal", "logEvents"];

/// The category a status is logged under.
pub fn category_of(status: Status) -> &'static str {
    match status {
        Status::Ok | Status::Pending => "logEvents",
        Status::Warning => "logStatusWarning",
        Status::Discard => "logStatusDiscard",
        Status::Error => "logStatusError",
        Status::Fatal => "logStatusFatal",
    }
}

/// Prepares a message for the logger: `#` → `##`, NUL bytes removed, at most
/// [`MAX_MESSAGE_CHARS`] characters (a cut message ends in `...`).
pub fn format_message(text: &str) -> CString {
    let mut out = String::with_capacity(text.len().min(4 * MAX_MESSAGE_CHARS) + 8);
    let mut chars = 0;
    for c in text.chars() {
        if c == '\0' {
            continue;
        }
        let width = if c == '#' { 2 } else { 1 };
        if chars + width > MAX_MESSAGE_CHARS - 3 {
            out.push_str("...");
            break;
        }
        if c == '#' {
            out.push_str("##");
        } else {
            out.push(c);
        }
        chars += width;
    }
    // No NUL remains, so this cannot fail; fall back to an empty message rather than panic.
    CString::new(out).unwrap_or_default()
}

/// A string for the C side, with any NUL byte removed (names and categories are ours or were
/// copied from C strings, so this only guards against the impossible).
fn c_string(text: &str) -> CString {
    CString::new(text.replace('\0', "")).unwrap_or_default()
}

/// The master's logger of one instance, with everything copied that it needs.
pub struct Logger {
    callback: Option<LoggerFunction>,
    environment: ComponentEnvironment,
    instance_name: CString,
    /// Debug logging (`loggingOn` of fmi2Instantiate / fmi2SetDebugLogging).
    debug_logging: bool,
    /// Categories enabled for debug logging; empty with `debug_logging` = the default ones.
    enabled_categories: Vec<&'static str>,
}

impl Logger {
    /// A logger for an instance.
    pub fn new(
        callback: Option<LoggerFunction>,
        environment: ComponentEnvironment,
        instance_name: &str,
        debug_logging: bool,
    ) -> Self {
        Logger {
            callback,
            environment,
            instance_name: c_string(instance_name),
            debug_logging,
            enabled_categories: Vec::new(),
        }
    }

    /// The instance name as given to fmi2Instantiate.
    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("")
    }

    /// `fmi2SetDebugLogging`: with no categories, `on` applies to all. Returns the first
    /// unknown category name, if any (nothing is changed then).
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Result<(), String> {
        let mut known = Vec::with_capacity(categories.len());
        for name in categories {
            match LOG_CATEGORIES.iter().find(|(c, _)| c == name) {
                Some((c, _)) => known.push(*c),
                None => return Err(name.clone()),
            }
        }
        if known.is_empty() {
            self.debug_logging = on;
            self.enabled_categories.clear();
        } else if on {
            if !self.debug_logging {
                self.enabled_categories.clear();
            } else if self.enabled_categories.is_empty() {
                self.enabled_categories = DEFAULT_CATEGORIES.to_vec();
            }
            self.debug_logging = true;
            for c in known {
                if !self.enabled_categories.contains(&c) {
                    self.enabled_categories.push(c);
                }
            }
        } else if self.debug_logging {
            if self.enabled_categories.is_empty() {
                self.enabled_categories = DEFAULT_CATEGORIES.to_vec();
            }
            self.enabled_categories.retain(|c| !known.contains(c));
            self.debug_logging = !self.enabled_categories.is_empty();
        }
        Ok(())
    }

    /// Whether a debug message of a category would be sent.
    pub fn is_enabled(&self, category: &str) -> bool {
        self.debug_logging
            && if self.enabled_categories.is_empty() {
                DEFAULT_CATEGORIES.contains(&category)
            } else {
                self.enabled_categories.contains(&category)
            }
    }

    /// Sends a message with a status. Warnings, discards, errors and fatal errors are always
    /// sent; other statuses only when their category is enabled.
    pub fn log(&self, status: Status, text: &str) {
        let category = category_of(status);
        let always =
            matches!(status, Status::Warning | Status::Discard | Status::Error | Status::Fatal);
        if always || self.is_enabled(category) {
            self.send(status, category, text);
        }
    }

    /// Sends a message whatever the enabled categories: for a warning the user must see even
    /// with debug logging off (the VTK output failing once and being switched off).
    pub fn log_always(&self, status: Status, text: &str) {
        self.send(status, category_of(status), text);
    }

    /// A debug message of a category (sent only when enabled).
    pub fn debug(&self, category: &'static str, text: &str) {
        if self.is_enabled(category) {
            self.send(Status::Ok, category, text);
        }
    }

    fn send(&self, status: Status, category: &str, text: &str) {
        let Some(callback) = self.callback else { return };
        let message = format_message(text);
        let category = c_string(category);
        const FORMAT: &[u8] = b"%s\0";
        // SAFETY: the master gave this function pointer to fmi2Instantiate for exactly this
        // call; every string argument is a NUL-terminated buffer that lives until it returns;
        // the format "%s" consumes exactly the one `char*` argument passed after it.
        unsafe {
            callback(
                self.environment,
                self.instance_name.as_ptr(),
                status.code(),
                category.as_ptr(),
                FORMAT.as_ptr().cast::<c_char>(),
                message.as_ptr(),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hash_is_escaped_and_nul_removed() {
        assert_eq!(format_message("a#b\0c%s").to_str().unwrap(), "a##bc%s");
    }

    #[test]
    fn long_messages_are_cut() {
        let text = "x".repeat(5000);
        let m = format_message(&text);
        let s = m.to_str().unwrap();
        assert_eq!(s.chars().count(), MAX_MESSAGE_CHARS);
        assert!(s.ends_with("..."));
        let hashes = "#".repeat(5000);
        assert!(format_message(&hashes).to_str().unwrap().chars().count() <= MAX_MESSAGE_CHARS);
    }

    #[test]
    fn debug_categories() {
        let mut logger = Logger::new(None, std::ptr::null_mut(), "i", false);
        assert!(!logger.is_enabled("logEvents"));
        logger.set_debug_logging(true, &[]).unwrap();
        assert!(logger.is_enabled("logEvents") && !logger.is_enabled("logCalls"));
        logger.set_debug_logging(true, &["logCalls".to_string()]).unwrap();
        assert!(logger.is_enabled("logEvents") && logger.is_enabled("logCalls"));
        logger.set_debug_logging(false, &["logCalls".to_string()]).unwrap();
        assert!(logger.is_enabled("logEvents") && !logger.is_enabled("logCalls"));
        assert_eq!(logger.set_debug_logging(true, &["nope".to_string()]), Err("nope".to_string()));
        logger.set_debug_logging(false, &[]).unwrap();
        logger.set_debug_logging(true, &["logEvents".to_string()]).unwrap();
        assert!(logger.is_enabled("logEvents") && !logger.is_enabled("logCalls"));
    }
}
