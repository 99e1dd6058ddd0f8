//! `modelDescription/modelDescription.xml` (§2.2) against the variable table
//! (`tankslosh::fmi::variables`): the file is parsed with quick-xml and every attribute that
//! importers rely on is compared with the table, so a change to one without the other fails
//! here. The same checks `fmpy validate` makes (start values, declared units, exact
//! InitialUnknowns, 1-based indices) are made here, without Python.

use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};
use std::collections::{BTreeMap, BTreeSet};
use tankslosh::fmi::description::{model_description_xml, DEFAULT_EXPERIMENT};
use tankslosh::fmi::parameters::Parameters;
use tankslosh::fmi::variables::{by_name, Causality, Value, VariableType, UNITS, VARIABLES};
use tankslosh::fmi::{GUID, MODEL_IDENTIFIER, MODEL_NAME};
use tankslosh::SimulationConfig;

const PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/modelDescription/modelDescription.xml");

type Attributes = BTreeMap<String, String>;

/// One `ScalarVariable` as read from the file.
#[derive(Debug)]
struct XmlVariable {
    attributes: Attributes,
    type_element: String,
    type_attributes: Attributes,
}

/// The parts of the file that the checks need.
#[derive(Debug, Default)]
struct XmlDescription {
    root: Attributes,
    co_simulation: Attributes,
    default_experiment: Attributes,
    units: Vec<String>,
    type_definitions: Vec<String>,
    log_categories: Vec<String>,
    variables: Vec<XmlVariable>,
    outputs: Vec<Attributes>,
    initial_unknowns: Vec<Attributes>,
    element_counts: BTreeMap<String, usize>,
}

fn attributes(e: &BytesStart) -> Attributes {
    e.attributes()
        .map(|a| {
            let a = a.expect("well-formed attribute");
            let key = a.key.as_ref().to_string();
            let value =
                a.normalized_value(XmlVersion::Explicit1_0).expect("attribute value").into_owned();
            (key, value)
        })
        .collect()
}

fn parse(text: &str) -> XmlDescription {
    let mut reader = Reader::from_str(text);
    reader.config_mut().trim_text(true);
    // XML forbids `--` inside comments; quick-xml checks it only when asked (lxml/fmpy always do).
    reader.config_mut().check_comments = true;
    let mut d = XmlDescription::default();
    let mut path: Vec<String> = Vec::new();
    loop {
        let event = reader.read_event().expect("well-formed XML");
        let (e, is_empty) = match &event {
            Event::Start(e) => (e.clone(), false),
            Event::Empty(e) => (e.clone(), true),
            Event::End(_) => {
                path.pop();
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let name = e.name().as_ref().to_string();
        *d.element_counts.entry(name.clone()).or_default() += 1;
        let parent = path.last().map(String::as_str).unwrap_or("");
        let attrs = attributes(&e);
        match (parent, name.as_str()) {
            ("", "fmiModelDescription") => d.root = attrs,
            ("fmiModelDescription", "CoSimulation") => d.co_simulation = attrs,
            ("fmiModelDescription", "DefaultExperiment") => d.default_experiment = attrs,
            ("UnitDefinitions", "Unit") => d.units.push(attrs["name"].clone()),
            ("TypeDefinitions", "SimpleType") => d.type_definitions.push(attrs["name"].clone()),
            ("LogCategories", "Category") => d.log_categories.push(attrs["name"].clone()),
            ("ModelVariables", "ScalarVariable") => d.variables.push(XmlVariable {
                attributes: attrs,
                type_element: String::new(),
                type_attributes: Attributes::new(),
            }),
            ("ScalarVariable", t) => {
                let v = d.variables.last_mut().expect("type element inside a ScalarVariable");
                assert!(v.type_element.is_empty(), "one type element per ScalarVariable");
                v.type_element = t.to_string();
                v.type_attributes = attrs;
            }
            ("Outputs", "Unknown") => d.outputs.push(attrs),
            ("InitialUnknowns", "Unknown") => d.initial_unknowns.push(attrs),
            _ => {}
        }
        if !is_empty {
            path.push(name);
        }
    }
    d
}

fn committed() -> XmlDescription {
    let text = std::fs::read_to_string(PATH).expect("modelDescription/modelDescription.xml exists");
    parse(&text)
}

#[test]
fn committed_file_is_up_to_date_with_the_table() {
    let text = std::fs::read_to_string(PATH).expect("modelDescription/modelDescription.xml exists");
    assert!(
        text == model_description_xml(),
        "modelDescription/modelDescription.xml is stale: run `cargo run --bin package-fmu -- --write-model-description`"
    );
}

#[test]
fn root_and_co_simulation_attributes() {
    let d = committed();
    assert_eq!(d.root["fmiVersion"], "2.0");
    assert_eq!(d.root["modelName"], MODEL_NAME);
    assert_eq!(d.root["guid"], GUID);
    assert_eq!(d.root["variableNamingConvention"], "structured");
    assert!(d.root.contains_key("generationTool"));
    assert_eq!(d.element_counts.get("ModelExchange"), None, "co-simulation only");
    let expected = [
        ("modelIdentifier", MODEL_IDENTIFIER),
        ("canHandleVariableCommunicationStepSize", "true"),
        ("canInterpolateInputs", "true"),
        ("maxOutputDerivativeOrder", "0"),
        ("canGetAndSetFMUstate", "true"),
        ("canSerializeFMUstate", "true"),
        ("canNotUseMemoryManagementFunctions", "true"),
        ("canBeInstantiatedOnlyOncePerProcess", "false"),
        ("needsExecutionTool", "false"),
    ];
    for (key, value) in expected {
        assert_eq!(d.co_simulation.get(key).map(String::as_str), Some(value), "CoSimulation {key}");
    }
    let (start, stop, step) = DEFAULT_EXPERIMENT;
    assert_eq!((start, stop, step), (0.0, 4.0, 0.01));
    assert_eq!(d.default_experiment["startTime"].parse::<f64>().unwrap(), start);
    assert_eq!(d.default_experiment["stopTime"].parse::<f64>().unwrap(), stop);
    assert_eq!(d.default_experiment["stepSize"].parse::<f64>().unwrap(), step);
}

#[test]
fn variables_match_the_table() {
    let d = committed();
    assert_eq!(d.variables.len(), VARIABLES.len(), "number of ScalarVariables");
    for (xml, v) in d.variables.iter().zip(VARIABLES.iter()) {
        let a = &xml.attributes;
        let name = v.name;
        assert_eq!(a["name"], name);
        assert_eq!(
            a["valueReference"].parse::<u32>().unwrap(),
            v.value_reference,
            "{name}: valueReference"
        );
        assert_eq!(a["causality"], v.causality.xml_name(), "{name}: causality");
        assert_eq!(a["variability"], v.variability.xml_name(), "{name}: variability");
        assert_eq!(
            a.get("initial").map(String::as_str),
            v.initial.map(|i| i.xml_name()),
            "{name}: initial"
        );
        assert_eq!(a["description"], v.description, "{name}: description");
        assert!(!v.description.is_empty(), "{name}: documented");
        assert_eq!(xml.type_element, v.xml_type(), "{name}: type");
        let t = &xml.type_attributes;
        assert_eq!(
            t.get("declaredType").map(String::as_str),
            v.enumeration().map(|e| e.name),
            "{name}: declaredType"
        );
        for (attribute, bound) in [("min", v.min), ("max", v.max)] {
            let found = t.get(attribute).map(|x| x.parse::<f64>().unwrap());
            assert_eq!(found, bound, "{name}: {attribute}");
        }
        let display =
            v.unit.and_then(|u| UNITS.iter().find(|d| d.name == u)).and_then(|u| u.display);
        assert_eq!(
            t.get("displayUnit").map(String::as_str),
            display.map(|d| d.0),
            "{name}: displayUnit"
        );
        assert_eq!(t.get("unit").map(String::as_str), v.unit, "{name}: unit");
        if v.variable_type == VariableType::Real {
            assert!(v.unit.is_some(), "{name}: every Real has a unit");
        }
        match (v.start(), t.get("start")) {
            (None, None) => {}
            (Some(Value::Real(x)), Some(s)) => {
                assert_eq!(
                    s.parse::<f64>().unwrap().to_bits(),
                    x.to_bits(),
                    "{name}: start {s} vs {x}"
                )
            }
            (Some(Value::Integer(i)), Some(s)) => {
                assert_eq!(s.parse::<i32>().unwrap(), i, "{name}: start")
            }
            (Some(Value::Boolean(b)), Some(s)) => {
                assert_eq!(s.parse::<bool>().unwrap(), b, "{name}: start")
            }
            (Some(Value::String(text)), Some(s)) => assert_eq!(s, &text, "{name}: start"),
            (expected, found) => panic!("{name}: start {expected:?} vs {found:?}"),
        }
        // FMI 2.0 §2.2.7: inputs and parameters need a start value; calculated outputs have none.
        match v.causality {
            Causality::Input | Causality::Parameter => {
                assert!(t.contains_key("start"), "{name}: start")
            }
            Causality::Output | Causality::CalculatedParameter => {
                assert_eq!(a.get("initial").map(String::as_str), Some("calculated"), "{name}");
                assert!(!t.contains_key("start"), "{name}: calculated outputs have no start");
            }
            Causality::Local => {}
        }
    }
}

#[test]
fn names_and_value_references_are_unique_and_structured() {
    let mut names = BTreeSet::new();
    let mut references = BTreeSet::new();
    for v in VARIABLES.iter() {
        assert!(names.insert(v.name), "duplicate name {}", v.name);
        assert!(
            references.insert(v.value_reference),
            "duplicate value reference {}",
            v.value_reference
        );
        assert!(
            v.name.split('.').all(|part| !part.is_empty()
                && part.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
                && part.chars().all(|c| c.is_ascii_alphanumeric())),
            "{} is not a structured name",
            v.name
        );
    }
}

#[test]
fn interface_names_are_the_documented_ones() {
    let inputs: Vec<&str> =
        VARIABLES.iter().filter(|v| v.causality == Causality::Input).map(|v| v.name).collect();
    assert_eq!(
        inputs,
        [
            "tank.x",
            "tank.y",
            "tank.z",
            "tank.roll",
            "tank.pitch",
            "tank.yaw",
            "tank.vx",
            "tank.vy",
            "tank.vz",
            "tank.wx",
            "tank.wy",
            "tank.wz"
        ]
    );
    let outputs: BTreeSet<&str> =
        VARIABLES.iter().filter(|v| v.causality == Causality::Output).map(|v| v.name).collect();
    for name in [
        "force.x",
        "force.y",
        "force.z",
        "moment.x",
        "moment.y",
        "moment.z",
        "centroid.x",
        "centroid.y",
        "centroid.z",
        "forceTank.x",
        "forceTank.y",
        "forceTank.z",
        "momentTank.x",
        "momentTank.y",
        "momentTank.z",
        "centroidTank.x",
        "centroidTank.y",
        "centroidTank.z",
        "liquid.mass",
        "liquid.volumeError",
        "liquid.kineticEnergy",
        "liquid.potentialEnergy",
        "liquid.volume",
        "liquid.minJacobian",
        "contact.maxPenetration",
        "liquid.maxRelativeSpeed",
        "solver.steps",
        "solver.newtonIterations",
        "solver.factorizations",
        "forceMean.x",
        "forceMean.y",
        "forceMean.z",
    ] {
        assert!(outputs.contains(name), "missing output {name}");
    }
    assert_eq!(outputs.len(), 32);
    let parameters: BTreeSet<&str> =
        VARIABLES.iter().filter(|v| v.causality == Causality::Parameter).map(|v| v.name).collect();
    for name in [
        "tank.radius",
        "tank.length",
        "tank.headDepth",
        "fill.height",
        "liquid.density",
        "liquid.viscosity",
        "liquid.bulkModulus",
        "liquid.bulkViscosity",
        "liquid.shearStabilization",
        "contact.stiffness",
        "contact.damping",
        "contact.huntCrossley",
        "contact.friction",
        "contact.frictionSlipSpeed",
        "contact.pointsPerEdge",
        "mesh.nx",
        "mesh.ny",
        "mesh.nz",
        "solver.method",
        "solver.maxStep",
        "solver.quadrature",
        "solver.volumetricRule",
        "solver.rhoInfinity",
        "solver.newtonTolerance",
        "solver.explicitSafety",
        "gravity",
        "fill.volumeFraction",
        "motion.velocityInputs",
        "vtk.directory",
        "vtk.interval",
        "vtk.pointsPerEdge",
        "solver.jacobianReuse",
        "solver.singlePrecision",
        "solver.secantUpdates",
        "solver.predictedConvergence",
        "solver.viscousThreshold",
    ] {
        assert!(parameters.contains(name), "missing parameter {name}");
    }
    // the one String variable: the VTK output directory, empty (off) by default
    let strings: Vec<&str> = VARIABLES
        .iter()
        .filter(|v| v.variable_type == VariableType::String)
        .map(|v| v.name)
        .collect();
    assert_eq!(strings, ["vtk.directory"]);
    assert_eq!(by_name("vtk.directory").unwrap().start(), Some(Value::String(String::new())));
}

#[test]
fn every_unit_is_declared_and_every_declared_unit_used() {
    let d = committed();
    let declared: BTreeSet<&str> = d.units.iter().map(String::as_str).collect();
    let table: BTreeSet<&str> = UNITS.iter().map(|u| u.name).collect();
    assert_eq!(declared, table, "UnitDefinitions vs UNITS");
    let used: BTreeSet<&str> = VARIABLES.iter().filter_map(|v| v.unit).collect();
    for unit in &used {
        assert!(declared.contains(unit), "unit {unit} is used but not declared");
    }
    assert_eq!(used, declared, "every declared unit is used");
}

#[test]
fn outputs_and_initial_unknowns_are_the_outputs_and_calculated_parameters() {
    let d = committed();
    let positions = |causality: Causality| -> Vec<usize> {
        let matching = VARIABLES.iter().enumerate().filter(|(_, v)| v.causality == causality);
        matching.map(|(i, _)| i + 1).collect()
    };
    let expected = positions(Causality::Output);
    let indices = |list: &[Attributes]| -> Vec<usize> {
        list.iter().map(|a| a["index"].parse().unwrap()).collect()
    };
    assert_eq!(indices(&d.outputs), expected, "ModelStructure/Outputs");
    let calculated = positions(Causality::CalculatedParameter);
    assert_eq!(calculated.len(), 1, "fill.heightUsed");
    let initial: Vec<usize> = calculated.into_iter().chain(expected.iter().copied()).collect();
    assert_eq!(indices(&d.initial_unknowns), initial, "ModelStructure/InitialUnknowns");
    for index in &expected {
        assert_eq!(
            d.variables[index - 1].attributes["causality"],
            "output",
            "index {index} is 1-based"
        );
    }
    for a in &d.outputs {
        assert_eq!(
            a.get("dependencies").map(String::as_str),
            Some(""),
            "outputs depend on no input directly"
        );
    }
}

#[test]
fn log_categories_match_the_logger() {
    let d = committed();
    let expected: Vec<&str> =
        tankslosh::fmi::logger::LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
    assert_eq!(d.log_categories, expected);
}

/// Every parameter has a binding of its own: writing a changed value through a row changes
/// the parameter set, reads back, and changes nothing that another row reads; start values are
/// the defaults of [`Parameters`] (for the simulation's, `SimulationConfig::default()`).
#[test]
fn parameters_bind_to_distinct_fields() {
    let default = SimulationConfig::default();
    assert_eq!(by_name("fill.height").unwrap().start(), Some(Value::Real(default.fill_height)));
    assert_eq!(by_name("mesh.nx").unwrap().start(), Some(Value::Integer(default.mesh.nx as i32)));
    let rows: Vec<_> = VARIABLES.iter().filter(|v| v.causality == Causality::Parameter).collect();
    for v in &rows {
        let mut parameters = Parameters::default();
        let start = v.start().expect("a parameter has a start value");
        assert_eq!(v.read(&mut parameters), Some(start.clone()), "{}", v.name);
        let new_value = match start {
            Value::Real(x) => Value::Real(x * 0.5 + 0.125),
            Value::Integer(i) => Value::Integer(if i == 1 { 2 } else { 1 }),
            Value::Boolean(b) => Value::Boolean(!b),
            Value::String(s) => Value::String(s + "x"),
        };
        v.write(&mut parameters, new_value.clone()).unwrap();
        assert_eq!(v.read(&mut parameters), Some(new_value), "{} reads back", v.name);
        assert_ne!(parameters, Parameters::default(), "{} changes the parameters", v.name);
        for other in rows.iter().filter(|o| o.name != v.name) {
            assert_eq!(
                other.read(&mut parameters),
                other.start(),
                "{} and {} bind to the same field",
                v.name,
                other.name
            );
        }
    }
}

/// The parser is not lenient: a broken file would fail these tests rather than pass them.
#[test]
fn parser_sees_a_changed_attribute() {
    let text = model_description_xml().replacen("valueReference=\"1\"", "valueReference=\"99\"", 1);
    let d = parse(&text);
    assert_eq!(d.variables[0].attributes["valueReference"], "99");
}

/// Modelica keywords (Modelica Language Specification 3.6, §2.3.3): importers that turn
/// structured names into Modelica records cannot use them as name components.
const MODELICA_KEYWORDS: [&str; 61] = [
    "algorithm",
    "and",
    "annotation",
    "block",
    "break",
    "class",
    "connect",
    "connector",
    "constant",
    "constrainedby",
    "der",
    "discrete",
    "each",
    "else",
    "elseif",
    "elsewhen",
    "encapsulated",
    "end",
    "enumeration",
    "equation",
    "expandable",
    "extends",
    "external",
    "false",
    "final",
    "flow",
    "for",
    "function",
    "if",
    "import",
    "impure",
    "in",
    "initial",
    "inner",
    "input",
    "loop",
    "model",
    "not",
    "operator",
    "or",
    "outer",
    "output",
    "package",
    "parameter",
    "partial",
    "protected",
    "public",
    "pure",
    "record",
    "redeclare",
    "replaceable",
    "return",
    "stream",
    "then",
    "true",
    "type",
    "when",
    "while",
    "within",
    "time",
    "optimization",
];

/// What an importer checks of the committed file: every Real parameter carries `min` (all of
/// them have a static lower bound), and `max` where its check has a static upper bound (the
/// list below); Real inputs have no static range and carry none; the selectors are
/// `Enumeration`s of a declared type with the codes of the configuration; no name component is
/// a Modelica keyword; every unit used is declared, with integer base-unit exponents or none.
#[test]
fn ranges_enumerations_names_and_units_are_what_importers_need() {
    let d = committed();
    let with_max = [
        "solver.maxStep",
        "solver.rhoInfinity",
        "solver.newtonTolerance",
        "solver.explicitSafety",
        "fill.volumeFraction",
    ];
    for (xml, v) in d.variables.iter().zip(VARIABLES.iter()) {
        let t = &xml.type_attributes;
        let numeric_parameter = v.causality == Causality::Parameter
            && matches!(xml.type_element.as_str(), "Real" | "Integer");
        if numeric_parameter {
            assert!(t.contains_key("min"), "{}: min", v.name);
            assert_eq!(t.contains_key("max"), v.max.is_some(), "{}: max as in the table", v.name);
            if xml.type_element == "Integer" || with_max.contains(&v.name) {
                assert!(t.contains_key("max"), "{}: max", v.name);
            }
        }
        if v.causality == Causality::Input {
            assert!(
                !t.contains_key("min") && !t.contains_key("max"),
                "{}: no static range",
                v.name
            );
        }
        for component in v.name.split('.') {
            assert!(!MODELICA_KEYWORDS.contains(&component), "{}: Modelica keyword", v.name);
        }
    }
    for (name, enumeration) in
        [("solver.method", "SolverMethod"), ("solver.volumetricRule", "VolumetricRule")]
    {
        let i = VARIABLES.iter().position(|v| v.name == name).unwrap();
        assert_eq!(d.variables[i].type_element, "Enumeration", "{name}");
        assert_eq!(d.variables[i].type_attributes["declaredType"], enumeration, "{name}");
        assert!(d.type_definitions.contains(&enumeration.to_string()), "{enumeration} declared");
    }
    let method = &tankslosh::fmi::variables::units::SOLVER_METHOD;
    for item in method.items {
        let kind = tankslosh::config::IntegratorKind::from_code(item.value).unwrap();
        assert_eq!(kind.code(), item.value, "{}", item.name);
    }
    let rule = &tankslosh::fmi::variables::units::VOLUMETRIC_RULE;
    for item in rule.items {
        let kind = tankslosh::config::VolumetricRule::from_code(item.value).unwrap();
        assert_eq!(kind.code(), item.value, "{}", item.name);
    }
    for v in VARIABLES.iter().filter(|v| v.variable_type == VariableType::Real) {
        let unit = v.unit.expect("every Real has a unit");
        assert!(d.units.iter().any(|u| u == unit), "{}: unit {unit} declared", v.name);
    }
    for roll in ["tank.roll", "tank.pitch", "tank.yaw"] {
        let i = VARIABLES.iter().position(|v| v.name == roll).unwrap();
        assert_eq!(d.variables[i].type_attributes["displayUnit"], "deg", "{roll}");
    }
}

/// The static bounds of the table are the configuration's checks: a value just outside a
/// bound is refused naming the parameter, the bound itself (or a value just inside) is not
/// refused for that parameter.
#[test]
fn static_bounds_agree_with_the_checks() {
    for v in VARIABLES.iter().filter(|v| v.causality == Causality::Parameter) {
        for (bound, outward) in [(v.min, -1.0), (v.max, 1.0)] {
            let Some(bound) = bound else { continue };
            let step = if v.variable_type == VariableType::Integer {
                1.0
            } else {
                1e-9_f64.max(bound.abs() * 1e-9)
            };
            let value = |x: f64| match v.variable_type {
                VariableType::Integer => Value::Integer(x as i32),
                _ => Value::Real(x),
            };
            let mut outside = Parameters::default();
            let refused = v
                .write(&mut outside, value(bound + outward * step))
                .err()
                .or_else(|| outside.simulation_config().err());
            assert_eq!(
                refused.map(|e| e.name),
                Some(v.name),
                "{} = {} refused",
                v.name,
                bound + outward * step
            );
            let mut inside = Parameters::default();
            v.write(&mut inside, value(bound - outward * step)).unwrap();
            if let Err(e) = inside.simulation_config() {
                assert_ne!(e.name, v.name, "{}: just inside its bound {bound}: {e}", v.name);
            }
        }
    }
}
