//! `modelDescription.xml` (FMI 2.0 standard §2.2), generated from the variable table.
//!
//! The committed file `modelDescription/modelDescription.xml` is this function's output:
//! regenerate it with `cargo run --bin package-fmu -- --write-model-description` after a change
//! of [`super::variables::table`]. The FMI tests (`tests/fmi/description.rs`) parse the committed file with
//! quick-xml and checks it, attribute by attribute, against the table (and that it is up to
//! date), so the packaged description and the binary cannot disagree.
//!
//! Choices:
//! - `ModelStructure/Outputs` lists every output with `dependencies=""`: an output at a
//!   communication point is a function of the liquid's state only; inputs set at t_n act
//!   through the next fmi2DoStep (no direct feedthrough).
//! - `InitialUnknowns` are the outputs and the calculated parameters (§2.2.8), without
//!   `dependencies`: the initial equilibrium depends on every input and parameter.
//! - `min`/`max` where a row has a static bound; a `DisplayUnit` `deg` for angles; the
//!   selectors as `Enumeration` variables of the types in `TypeDefinitions` (§2.2.3).
//! - No `generationDateAndTime`, so the file is reproducible.

use super::logger::LOG_CATEGORIES;
use super::variables::{Causality, Value, Variable, VariableType, ENUMERATIONS, UNITS, VARIABLES};
use super::{GUID, MODEL_IDENTIFIER, MODEL_NAME};
use std::fmt::Write;

/// `DefaultExperiment`: startTime, stopTime, stepSize \[s\].
pub const DEFAULT_EXPERIMENT: (f64, f64, f64) = (0.0, 4.0, 0.01);

/// The `generationTool` attribute.
pub fn generation_tool() -> String {
    format!("tankslosh {} (src/fmi/description.rs)", env!("CARGO_PKG_VERSION"))
}

/// One-sentence description of the model (the `description` attribute).
pub const MODEL_DESCRIPTION: &str = "Liquid sloshing in a railway tank car: total-Lagrangian ANCF liquid bricks with penalty incompressibility and penalty wall contact (Shi, Wang and Wu 2018); inputs: tank pose and velocity; outputs: force and moment of the liquid on the tank";

/// Escapes text for an XML attribute value.
pub fn escape_attribute(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// Formats a Real so that parsing it gives back the same f64 (Rust's `{:?}` is the shortest
/// round-trip representation), in a form XML schema `xs:double` accepts (`1e-8`, `1000.0`).
pub fn format_real(x: f64) -> String {
    format!("{x:?}")
}

/// A value as it appears in a `start` attribute (Real: shortest round-trip form; String:
/// XML-escaped).
pub fn start_text(value: &Value) -> String {
    match value {
        Value::Real(x) => format_real(*x),
        Value::Integer(i) => i.to_string(),
        Value::Boolean(b) => b.to_string(),
        Value::String(text) => escape_attribute(text),
    }
}

/// 1-based indices (positions in `ModelVariables`) of the outputs.
pub fn output_indices() -> Vec<usize> {
    VARIABLES
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| i + 1)
        .collect()
}

/// 1-based indices of the initial unknowns: outputs with initial approx/calculated, and
/// calculated parameters (§2.2.8).
pub fn initial_unknown_indices() -> Vec<usize> {
    VARIABLES
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            (v.causality == Causality::Output && v.initial.is_some())
                || v.causality == Causality::CalculatedParameter
        })
        .map(|(i, _)| i + 1)
        .collect()
}

fn write_variable(xml: &mut String, index: usize, v: &Variable) {
    let _ = writeln!(xml, "    <!-- {index} -->");
    let _ = write!(
        xml,
        "    <ScalarVariable name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"",
        escape_attribute(v.name),
        v.value_reference,
        escape_attribute(v.description),
        v.causality.xml_name(),
        v.variability.xml_name()
    );
    if let Some(initial) = v.initial {
        let _ = write!(xml, " initial=\"{}\"", initial.xml_name());
    }
    xml.push_str(">\n");
    let _ = write!(xml, "      <{}", v.xml_type());
    if let Some(enumeration) = v.enumeration() {
        let _ = write!(xml, " declaredType=\"{}\"", enumeration.name);
    }
    if let Some(unit) = v.unit {
        let _ = write!(xml, " unit=\"{}\"", escape_attribute(unit));
        if let Some((display, _)) = UNITS.iter().find(|u| u.name == unit).and_then(|u| u.display) {
            let _ = write!(xml, " displayUnit=\"{display}\"");
        }
    }
    for (name, bound) in [("min", v.min), ("max", v.max)] {
        if let Some(x) = bound {
            let text = match v.variable_type {
                VariableType::Real => format_real(x),
                _ => format!("{}", x as i64),
            };
            let _ = write!(xml, " {name}=\"{text}\"");
        }
    }
    if let Some(start) = v.start() {
        let _ = write!(xml, " start=\"{}\"", start_text(&start));
    }
    xml.push_str("/>\n    </ScalarVariable>\n");
}

/// The complete `modelDescription.xml`.
pub fn model_description_xml() -> String {
    let mut xml = String::with_capacity(32 * 1024);
    let (start, stop, step) = DEFAULT_EXPERIMENT;
    xml.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    xml.push_str("<!-- Generated from src/fmi/variables/table.rs by the package-fmu binary (option write-model-description); checked by tests/fmi/description.rs. Do not edit by hand. -->\n");
    let _ = writeln!(
        xml,
        "<fmiModelDescription\n  fmiVersion=\"2.0\"\n  modelName=\"{MODEL_NAME}\"\n  guid=\"{GUID}\"\n  description=\"{}\"\n  version=\"{}\"\n  generationTool=\"{}\"\n  variableNamingConvention=\"structured\"\n  numberOfEventIndicators=\"0\">",
        escape_attribute(MODEL_DESCRIPTION),
        env!("CARGO_PKG_VERSION"),
        escape_attribute(&generation_tool()),
    );
    let _ = writeln!(
        xml,
        "  <CoSimulation\n    modelIdentifier=\"{MODEL_IDENTIFIER}\"\n    canHandleVariableCommunicationStepSize=\"true\"\n    canInterpolateInputs=\"true\"\n    maxOutputDerivativeOrder=\"0\"\n    canGetAndSetFMUstate=\"true\"\n    canSerializeFMUstate=\"true\"\n    canNotUseMemoryManagementFunctions=\"true\"\n    canBeInstantiatedOnlyOncePerProcess=\"false\"\n    needsExecutionTool=\"false\"/>"
    );
    xml.push_str("  <UnitDefinitions>\n");
    for unit in &UNITS {
        match unit.base_exponents {
            Some(exponents) => {
                let _ = write!(
                    xml,
                    "    <Unit name=\"{}\">\n      <BaseUnit",
                    escape_attribute(unit.name)
                );
                for (symbol, e) in ["kg", "m", "s", "rad"].iter().zip(exponents) {
                    if e != 0 {
                        let _ = write!(xml, " {symbol}=\"{e}\"");
                    }
                }
                xml.push_str("/>\n");
                if let Some((display, factor)) = unit.display {
                    let _ = writeln!(
                        xml,
                        "      <DisplayUnit name=\"{display}\" factor=\"{}\"/>",
                        format_real(factor)
                    );
                }
                xml.push_str("    </Unit>\n");
            }
            None => {
                let _ = writeln!(xml, "    <Unit name=\"{}\"/>", escape_attribute(unit.name));
            }
        }
    }
    xml.push_str("  </UnitDefinitions>\n  <TypeDefinitions>\n");
    for e in ENUMERATIONS {
        let _ = writeln!(
            xml,
            "    <SimpleType name=\"{}\" description=\"{}\">\n      <Enumeration>",
            e.name,
            escape_attribute(e.description)
        );
        for item in e.items {
            let _ = writeln!(
                xml,
                "        <Item name=\"{}\" value=\"{}\" description=\"{}\"/>",
                item.name,
                item.value,
                escape_attribute(item.description)
            );
        }
        xml.push_str("      </Enumeration>\n    </SimpleType>\n");
    }
    xml.push_str("  </TypeDefinitions>\n  <LogCategories>\n");
    for (name, description) in &LOG_CATEGORIES {
        let _ = writeln!(
            xml,
            "    <Category name=\"{name}\" description=\"{}\"/>",
            escape_attribute(description)
        );
    }
    xml.push_str("  </LogCategories>\n");
    let _ = writeln!(
        xml,
        "  <DefaultExperiment startTime=\"{}\" stopTime=\"{}\" stepSize=\"{}\"/>",
        trim_real(start),
        trim_real(stop),
        trim_real(step)
    );
    xml.push_str("  <ModelVariables>\n");
    for (i, v) in VARIABLES.iter().enumerate() {
        write_variable(&mut xml, i + 1, v);
    }
    xml.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    for index in output_indices() {
        let _ = writeln!(xml, "      <Unknown index=\"{index}\" dependencies=\"\"/>");
    }
    xml.push_str("    </Outputs>\n    <InitialUnknowns>\n");
    for index in initial_unknown_indices() {
        let _ = writeln!(xml, "      <Unknown index=\"{index}\"/>");
    }
    xml.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    xml
}

/// `0`, `4`, `0.01`: a Real without a trailing `.0`.
fn trim_real(x: f64) -> String {
    let s = format_real(x);
    s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
}
