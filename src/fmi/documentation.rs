//! The FMU's `documentation/index.html` (FMI 2.0 standard §2.1.9 / §4.3: the `documentation`
//! directory of the archive), generated so that every variable's unit and meaning come from
//! the same table as `modelDescription.xml`.

use super::description::{escape_attribute as escape, start_text, DEFAULT_EXPERIMENT};
use super::logger::LOG_CATEGORIES;
use super::variables::{Causality, Variable, UNITS, VARIABLES};
use super::{GUID, MODEL_IDENTIFIER};
use std::fmt::Write;

fn variable_rows(html: &mut String, causality: Causality) {
    html.push_str("<table>\n<tr><th>Name</th><th>Value reference</th><th>Type</th><th>Unit</th><th>Start</th><th>Meaning</th></tr>\n");
    for v in VARIABLES.iter().filter(|v| v.causality == causality) {
        let _ = writeln!(
            html,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(v.name),
            v.value_reference,
            type_text(v),
            v.unit.map(escape).unwrap_or_else(|| "&ndash;".to_string()),
            v.start().map(|s| start_text(&s)).unwrap_or_else(|| "calculated".to_string()),
            escape(v.description)
        );
    }
    html.push_str("</table>\n");
}

fn type_text(v: &Variable) -> String {
    let range = match (v.min, v.max) {
        (None, None) => String::new(),
        _ => format!("; {}", v.range_text()),
    };
    match v.enumeration() {
        Some(e) => {
            let items: Vec<String> =
                e.items.iter().map(|i| format!("{} = {}", i.value, i.name)).collect();
            format!("Enumeration {} ({}; {})", e.name, v.variability.xml_name(), items.join(", "))
        }
        None => format!("{} ({}{range})", v.xml_type(), v.variability.xml_name()),
    }
}

/// The documentation page. `glibc` names the C library the binary was built against.
pub fn index_html(glibc: Option<&str>) -> String {
    let mut html = String::with_capacity(48 * 1024);
    let (start, stop, step) = DEFAULT_EXPERIMENT;
    let _ = write!(
        html,
        r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>TankSlosh FMU</title>
<style>
body {{ font-family: sans-serif; max-width: 60em; margin: 2em auto; line-height: 1.4; }}
table {{ border-collapse: collapse; margin: 1em 0; }}
td, th {{ border: 1px solid #bbb; padding: 0.2em 0.5em; vertical-align: top; }}
th {{ background: #eee; }}
code {{ white-space: nowrap; }}
</style>
</head>
<body>
<h1>TankSlosh &ndash; liquid sloshing in a railway tank car</h1>
<p>FMI 2.0 co-simulation FMU <code>{MODEL_IDENTIFIER}</code>, version {version}, GUID <code>{GUID}</code>.</p>

<h2>What it computes</h2>
<p>The liquid in a partially filled tank (a cylinder of radius <code>tank.radius</code> and length
<code>tank.length</code>, with flat or semi-ellipsoidal heads) whose motion is prescribed by the master
through the inputs <code>tank.*</code>. The FMU returns the force and moment the liquid exerts on the
tank (world and tank frame), the liquid's centroid and diagnostics of the solution. Coupled to a
vehicle model, the force and moment are applied to the car body; the car body's motion is fed back
as the tank inputs.</p>

<h2>Method</h2>
<p>After Shi, Wang &amp; Wu (2018), &ldquo;Liquid sloshing simulating in railway tank car based on total
Lagrangian approach&rdquo;, <em>Journal of Dynamics and Control</em>,
DOI <a href="https://doi.org/10.6052/1672-6553-2018-008">10.6052/1672-6553-2018-008</a>:</p>
<ul>
<li>The liquid is a mesh of <code>mesh.nx</code> &times; <code>mesh.ny</code> &times; <code>mesh.nz</code>
absolute-nodal-coordinate-formulation (ANCF) bricks: 8 nodes, each with its position and three
position gradients (96 coordinates per element), in a total-Lagrangian description.</li>
<li>Viscosity enters as a Newtonian stress on the rate of deformation (<code>liquid.viscosity</code>);
incompressibility as penalty energies on the volume ratio J = det F: &frac12;k(J&minus;1)&sup2; and
&frac12;c J&#775;&sup2; per unit reference volume (<code>liquid.bulkModulus</code>,
<code>liquid.bulkViscosity</code>), evaluated as chosen by <code>solver.volumetricRule</code>.</li>
<li>The liquid touches the rigid, moving tank through penalty contact at
<code>contact.pointsPerEdge</code>&sup2; sample points per boundary face: pressure
p = K &delta;<sup>3/2</sup>(1 + &chi;&delta;&#775;) + C &delta;&#775;|&delta;&#775;| (paper eq. 19),
optionally with regularized Coulomb friction.</li>
<li>Time integration: explicit central differences with the automatic stable step
(<code>solver.method</code> = 1) or implicit generalized-&alpha; with Newton iterations
(<code>solver.method</code> = 2), internal steps at most <code>solver.maxStep</code>.</li>
<li>Initialization: the liquid starts in hydrostatic equilibrium relative to the tank at its initial
pose, moving rigidly with the tank's initial velocity (<code>tank.v*</code>, <code>tank.w*</code>,
always read at initialization).</li>
<li>Inside a communication step the tank follows a C&sup1; cubic Hermite path extrapolated from the
inputs received so far (velocities when <code>motion.velocityInputs</code> is true or input
derivatives are set with fmi2SetRealInputDerivatives, else a cubic through the last four poses), so
position and velocity of the wall are continuous at every communication point.</li>
</ul>

<h2>Frames and conventions</h2>
<ul>
<li>World frame: z up, gravity <code>gravity</code> along &minus;z.</li>
<li>Tank frame: origin at the tank centre on its axis, x along the axis, z up when the tank is level.</li>
<li>Orientation: intrinsic z-y-x angles, A = R<sub>z</sub>(yaw) R<sub>y</sub>(pitch) R<sub>x</sub>(roll)
maps tank-frame vectors to the world.</li>
<li>Velocities and angular velocities (<code>tank.v*</code>, <code>tank.w*</code>) are world-frame.</li>
<li>Forces are those of the liquid on the tank; moments are about the tank origin.</li>
</ul>

<h2>Assumptions and limits</h2>
<ul>
<li>The tank is rigid; its motion is prescribed (no feedback inside the FMU).</li>
<li>The liquid stays one connected body: no splashing, breaking waves or separation of drops; very
violent sloshing distorts the mesh (watch <code>liquid.minJacobian</code>, which must stay positive).</li>
<li>Incompressibility is approximate (penalty): <code>liquid.volumeError</code> reports V/V<sub>0</sub> &minus; 1.</li>
<li>The contact is a penalty: the liquid penetrates the wall by about <code>contact.maxPenetration</code>.</li>
<li>No air or vapour pressure above the free surface (the ullage space is empty and at zero pressure).</li>
<li>fill.height must lie strictly between 0 and 2&nbsp;tank.radius; fill.volumeFraction (heads included), when set, gives the fill height instead (reported as fill.heightUsed).</li>
<li><code>tank.length</code> is the length of the cylindrical part only; the heads add 2&nbsp;<code>tank.headDepth</code> to the overall length.</li>
</ul>

<h2>Using the FMU</h2>
<ul>
<li>Default experiment: startTime {start}, stopTime {stop}, stepSize {step} s. Variable communication
step sizes are accepted; the internal step never exceeds <code>solver.maxStep</code>.</li>
<li>Inputs may be set before fmi2SetupExperiment; parameters are fixed: they can be set only before
fmi2ExitInitializationMode. Invalid parameters are reported at fmi2ExitInitializationMode with their
allowed range.</li>
<li>A non-finite input or parameter is refused by fmi2SetReal and again by the next fmi2DoStep.</li>
<li>When a step cannot be completed (non-finite state, Newton failure), fmi2DoStep returns fmi2Discard,
keeps the state of the step's start (fmi2LastSuccessfulTime) and the outputs of that time.</li>
<li>FMU states can be saved, restored, serialized and loaded into another instance or process
(<code>canGetAndSetFMUstate</code>, <code>canSerializeFMUstate</code>); a restored state continues
bit-identically.</li>
<li>Several instances may be used in one process and stepped from different threads.</li>
<li>Not provided: directional derivatives, output derivatives, asynchronous steps (fmi2CancelStep).</li>
</ul>

<h2>Platform</h2>
<p>The archive holds two binaries of the same code: <code>binaries/linux64/{MODEL_IDENTIFIER}.so</code> for
x86-64 Linux and <code>binaries/win64/{MODEL_IDENTIFIER}.dll</code> for 64-bit Windows (an FMU packaged with
<code>package-fmu --linux64-only</code> leaves the DLL out).</p>
<p>Linux: the <code>.so</code> was built against {glibc}; it needs that glibc version or a newer one on
the machine that loads it.</p>
<p>Windows: the DLL needs Windows 10 or later (it imports <code>ProcessPrng</code> from
<code>bcryptprimitives.dll</code>) and no runtime DLL besides Windows' own.</p>
"#,
        version = env!("CARGO_PKG_VERSION"),
        glibc = escape(glibc.unwrap_or("the GNU C library (glibc) of the build machine")),
        start = start,
        stop = stop,
        step = step,
    );
    html.push_str("\n<h2>Inputs</h2>\n");
    variable_rows(&mut html, Causality::Input);
    html.push_str("<h2>Parameters</h2>\n<p>All parameters are fixed (set before the end of initialization). Start values are the defaults of the simulation.</p>\n");
    variable_rows(&mut html, Causality::Parameter);
    html.push_str(
        "<h2>Calculated parameters</h2>\n<p>Computed at initialization from the parameters.</p>\n",
    );
    variable_rows(&mut html, Causality::CalculatedParameter);
    html.push_str(
        "<h2>Outputs</h2>\n<p>All outputs are valid from fmi2ExitInitializationMode on.</p>\n",
    );
    variable_rows(&mut html, Causality::Output);
    html.push_str("<h2>Units</h2>\n<table>\n<tr><th>Unit</th><th>Meaning</th></tr>\n");
    for unit in &UNITS {
        let _ = writeln!(
            html,
            "<tr><td><code>{}</code></td><td>{}</td></tr>",
            escape(unit.name),
            escape(unit.meaning)
        );
    }
    html.push_str(
        "</table>\n<h2>Log categories</h2>\n<table>\n<tr><th>Category</th><th>Meaning</th></tr>\n",
    );
    for (name, meaning) in &LOG_CATEGORIES {
        let _ = writeln!(html, "<tr><td><code>{name}</code></td><td>{}</td></tr>", escape(meaning));
    }
    html.push_str("</table>\n<p>Errors, fatal errors and discarded steps are always logged; other categories when debug logging is on.</p>\n</body>\n</html>\n");
    html
}
