//! Unit and type definitions (FMI 2.0 standard §2.2.2 `UnitDefinitions`, §2.2.3
//! `TypeDefinitions`): every unit a variable uses, and the enumeration types of the selector
//! parameters.

/// A unit of `UnitDefinitions` (§2.2.2) with its SI base-unit exponents.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitDefinition {
    pub name: &'static str,
    /// Exponents of kg, m, s, rad; `None` when they are not integers (FMI 2.0 base-unit
    /// exponents are integers), e.g. `Pa/m1.5`: the unit is declared without `BaseUnit`.
    pub base_exponents: Option<[i32; 4]>,
    pub meaning: &'static str,
    /// A `DisplayUnit` (§2.2.2): its name and the factor from this unit to it; the variables of
    /// this unit name it as their `displayUnit`.
    pub display: Option<(&'static str, f64)>,
}

const fn unit(
    name: &'static str,
    kg: i32,
    m: i32,
    s: i32,
    rad: i32,
    meaning: &'static str,
) -> UnitDefinition {
    UnitDefinition { name, base_exponents: Some([kg, m, s, rad]), meaning, display: None }
}

/// deg per rad: the `DisplayUnit` factor of angles (value in deg = factor × value in rad).
pub const DEGREES_PER_RADIAN: f64 = 180.0 / std::f64::consts::PI;

/// Every unit used by a variable.
pub static UNITS: [UnitDefinition; 18] = [
    unit("1", 0, 0, 0, 0, "dimensionless"),
    unit("m", 0, 1, 0, 0, "metre"),
    unit("m/s", 0, 1, -1, 0, "metre per second"),
    unit("m/s2", 0, 1, -2, 0, "metre per second squared"),
    unit("m3", 0, 3, 0, 0, "cubic metre"),
    UnitDefinition { display: Some(("deg", DEGREES_PER_RADIAN)), ..unit("rad", 0, 0, 0, 1, "radian") },
    UnitDefinition {
        display: Some(("deg/s", DEGREES_PER_RADIAN)),
        ..unit("rad/s", 0, 0, -1, 1, "radian per second")
    },
    unit("s", 0, 0, 1, 0, "second"),
    unit("s/m", 0, -1, 1, 0, "second per metre (Hunt-Crossley factor)"),
    unit("kg", 1, 0, 0, 0, "kilogram"),
    unit("kg/m3", 1, -3, 0, 0, "kilogram per cubic metre"),
    unit("N", 1, 1, -2, 0, "newton = kg.m/s2"),
    unit("N.m", 1, 2, -2, 0, "newton metre = kg.m2/s2"),
    unit("J", 1, 2, -2, 0, "joule = kg.m2/s2"),
    unit("Pa", 1, -1, -2, 0, "pascal = kg/(m.s2)"),
    unit("Pa.s", 1, -1, -1, 0, "pascal second = kg/(m.s)"),
    unit("Pa.s2/m2", 1, -3, 0, 0, "pascal second squared per square metre = kg/m3"),
    UnitDefinition {
        name: "Pa/m1.5",
        base_exponents: None,
        meaning: "pascal per metre^1.5 = kg.m^-2.5.s^-2 (contact pressure per penetration^1.5); declared without BaseUnit, whose exponents are integers in FMI 2.0",
        display: None,
    },
];

/// One item of an enumeration type (§2.2.3 `Item`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EnumerationItem {
    pub name: &'static str,
    pub value: i32,
    pub description: &'static str,
}

/// An enumeration type (§2.2.3 `SimpleType` with `Enumeration`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Enumeration {
    /// The type's name, referenced by `declaredType`.
    pub name: &'static str,
    pub description: &'static str,
    pub items: &'static [EnumerationItem],
}

impl Enumeration {
    /// The allowed codes in words, e.g. `solver.method = 1 (explicit) or 2 (implicit)`.
    pub fn choices_text(&self, variable: &str) -> String {
        let words: Vec<String> =
            self.items.iter().map(|i| format!("{} ({})", i.value, i.name)).collect();
        match words.split_last() {
            Some((last, [])) => format!("{variable} = {last}"),
            Some((last, rest)) => format!("{variable} = {} or {last}", rest.join(", ")),
            None => format!("{variable}: no value"),
        }
    }
}

const fn item(name: &'static str, value: i32, description: &'static str) -> EnumerationItem {
    EnumerationItem { name, value, description }
}

/// `solver.method`: the time integrator (codes of [`crate::config::IntegratorKind::code`]).
pub static SOLVER_METHOD: Enumeration = Enumeration {
    name: "SolverMethod",
    description: "Time integrator",
    items: &[
        item("explicit", 1, "Central difference with the automatic stable step"),
        item("implicit", 2, "Generalized-alpha with Newton iterations"),
    ],
};

/// `solver.volumetricRule`: where J - 1 is evaluated (codes of
/// [`crate::config::VolumetricRule::code`]).
pub static VOLUMETRIC_RULE: Enumeration = Enumeration {
    name: "VolumetricRule",
    description: "Where the incompressibility penalty J-1 is evaluated",
    items: &[
        item("full", 1, "At every point of the element quadrature"),
        item("reduced", 2, "At the 2x2x2 Gauss points"),
        item("meanDilatation", 3, "Once per element, with the mean dilatation V/V0"),
    ],
};

/// Every enumeration type (`TypeDefinitions`).
pub static ENUMERATIONS: [&Enumeration; 2] = [&SOLVER_METHOD, &VOLUMETRIC_RULE];
