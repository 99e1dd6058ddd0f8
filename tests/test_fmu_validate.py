"""The FMU as an importer sees it: fmpy's validator finds no problem, and the model description
read by fmpy declares the interface of README.md ("Variables") with the right causality,
variability, type, unit and default.

Units are checked by their dimension (the exponents of the SI base units that
<UnitDefinitions> declares), not by the spelling of their names.
"""

import pytest

import tankslosh as scenes

# SI base-unit exponents of the units used below (kg, m, s); rad is allowed as an extra
# base unit of angles or left out (both are legal FMI declarations).
M = {"m": 1}
RAD = {"rad": 1}
M_S = {"m": 1, "s": -1}
RAD_S = {"rad": 1, "s": -1}
S = {"s": 1}
KG = {"kg": 1}
N = {"kg": 1, "m": 1, "s": -2}
NM = {"kg": 1, "m": 2, "s": -2}
J = NM
PA = {"kg": 1, "m": -1, "s": -2}
PA_S = {"kg": 1, "m": -1, "s": -1}
KG_M3 = {"kg": 1, "m": -3}
M_S2 = {"m": 1, "s": -2}
M3 = {"m": 3}
S_M = {"s": 1, "m": -1}
ONE = {}  # dimensionless: unit "1" (or no unit)
ANY = None  # unit not checked (e.g. contact.stiffness [Pa/m^1.5] has no integer exponents)

INPUT_UNITS = dict(zip(scenes.INPUTS, [M, M, M, RAD, RAD, RAD, M_S, M_S, M_S, RAD_S, RAD_S, RAD_S]))

# name: (type, unit, default or None when the default is not fixed by the interface)
PARAMETERS = {
    "tank.radius": ("Real", M, 1.4),
    "tank.length": ("Real", M, 12.0),
    "tank.headDepth": ("Real", M, 0.0),
    "fill.height": ("Real", M, 1.4),
    "liquid.density": ("Real", KG_M3, 1000.0),
    "liquid.viscosity": ("Real", PA_S, 9.3e-4),
    "liquid.bulkModulus": ("Real", PA, 1e6),
    "liquid.bulkViscosity": ("Real", PA_S, 1e4),
    "contact.stiffness": ("Real", ANY, None),
    "contact.damping": ("Real", ANY, None),
    "contact.huntCrossley": ("Real", S_M, None),
    "contact.friction": ("Real", ONE, 0.0),
    "contact.pointsPerEdge": ("Integer", ANY, None),
    "mesh.nx": ("Integer", ANY, None),
    "mesh.ny": ("Integer", ANY, None),
    "mesh.nz": ("Integer", ANY, None),
    "solver.method": ("Enumeration", ANY, None),
    "solver.maxStep": ("Real", S, None),
    "solver.quadrature": ("Integer", ANY, None),
    "solver.volumetricRule": ("Enumeration", ANY, None),
    "gravity": ("Real", M_S2, 9.81),
    "motion.velocityInputs": ("Boolean", ANY, False),
    "solver.jacobianReuse": ("Boolean", ANY, True),
    "solver.singlePrecision": ("Boolean", ANY, True),
    "solver.secantUpdates": ("Boolean", ANY, True),
    "solver.predictedConvergence": ("Boolean", ANY, True),
    "solver.viscousThreshold": ("Real", ONE, 1e-4),
    "vtk.directory": ("String", ANY, ""),
    "vtk.interval": ("Real", S, 0.1),
    "vtk.pointsPerEdge": ("Integer", ANY, None),
}

OUTPUT_UNITS = {
    **{n: N for n in scenes.FORCE + scenes.FORCE_TANK + scenes.FORCE_MEAN},
    **{n: NM for n in scenes.MOMENT + scenes.MOMENT_TANK},
    **{n: M for n in scenes.CENTROID + scenes.CENTROID_TANK},
    "liquid.mass": KG,
    "liquid.volumeError": ONE,
    "liquid.kineticEnergy": J,
    "liquid.potentialEnergy": J,
    "liquid.volume": M3,
    "liquid.minJacobian": ONE,
    "contact.maxPenetration": M,
    "liquid.maxRelativeSpeed": M_S,
}
assert set(OUTPUT_UNITS) == set(scenes.OUTPUTS)

BASE = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


def dimension(md, var):
    """Base-unit exponents of a variable's unit (its own or its declared type's); {} when it
    has none."""
    unit = var.unit or (var.declaredType.unit if var.declaredType is not None else None)
    if unit is None:
        return {}
    units = {u.name: u for u in md.unitDefinitions}
    assert unit in units, f"{var.name}: unit {unit!r} is not declared in <UnitDefinitions>"
    base = units[unit].baseUnit
    if base is None:
        return {}
    assert base.factor == 1.0 and base.offset == 0.0, f"{var.name}: unit {unit!r} is not SI"
    return {k: getattr(base, k) for k in BASE if getattr(base, k)}


def check_unit(md, var, expected):
    if expected is ANY:
        return
    got = dimension(md, var)
    angles = [e for e in (RAD, RAD_S) if e is expected]
    if angles:  # rad may be declared as a base unit or left out
        ok = got in (expected, {k: v for k, v in expected.items() if k != "rad"})
    else:
        ok = got == expected
    assert ok, f"{var.name}: unit {var.unit!r} has dimension {got}, expected {expected}"


def parse_start(var):
    if var.start is None:
        return None
    if var.type == "Real":
        return float(var.start)
    if var.type in ("Integer", "Enumeration"):
        return int(var.start)
    if var.type == "Boolean":
        return str(var.start).lower() in ("true", "1")
    return var.start


@pytest.fixture(scope="module")
def variables(model_description):
    return {v.name: v for v in model_description.modelVariables}


def test_validate_fmu_reports_no_problems(fmu_path):
    from fmpy.validation import validate_fmu

    problems = validate_fmu(fmu_path)
    assert problems == [], "fmpy.validate_fmu found problems:\n" + "\n".join(problems)


def test_archive_layout(fmu_path):
    # what importers rely on (FMI 2.0 §2.3 and the notes of real importers): '/' separators, no
    # leading './', only the Store and Deflate methods, no zip64; the binary stored, so that an
    # importer unzipping the FMU at every run (fmpy) does not inflate it each time
    import zipfile
    with zipfile.ZipFile(fmu_path) as z:
        infos = {i.filename: i for i in z.infolist()}
    assert "modelDescription.xml" in infos
    binary = "binaries/linux64/TankSlosh.so"
    assert binary in infos
    for name, info in infos.items():
        assert "\\" not in name and not name.startswith("./") and not name.startswith("/"), name
        assert info.compress_type in (zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED), name
        assert info.file_size < 2**32 and info.header_offset < 2**32, name
    assert infos[binary].compress_type == zipfile.ZIP_STORED
    assert infos["modelDescription.xml"].compress_type == zipfile.ZIP_DEFLATED


def test_co_simulation_capabilities(model_description):
    md = model_description
    assert md.fmiVersion == "2.0"
    assert md.coSimulation is not None, "not a co-simulation FMU"
    cs = md.coSimulation
    assert cs.modelIdentifier == scenes.MODEL_IDENTIFIER
    assert cs.canHandleVariableCommunicationStepSize
    assert cs.canInterpolateInputs  # fmi2SetRealInputDerivatives
    assert md.variableNamingConvention == "structured"
    assert md.defaultExperiment is not None and md.defaultExperiment.stepSize is not None, \
        "DefaultExperiment must give the preferred communication step"
    assert float(md.defaultExperiment.stepSize) > 0


def test_names_are_unique(model_description):
    names = [v.name for v in model_description.modelVariables]
    assert len(names) == len(set(names))


@pytest.mark.parametrize("name", scenes.INPUTS)
def test_inputs(model_description, variables, name):
    assert name in variables, f"input {name} missing"
    v = variables[name]
    assert (v.type, v.causality, v.variability) == ("Real", "input", "continuous"), name
    assert parse_start(v) == 0.0, f"{name}: start must be 0"
    check_unit(model_description, v, INPUT_UNITS[name])


@pytest.mark.parametrize("name", sorted(PARAMETERS))
def test_parameters(model_description, variables, name):
    assert name in variables, f"parameter {name} missing"
    v = variables[name]
    typ, unit, default = PARAMETERS[name]
    assert v.causality == "parameter", f"{name}: causality {v.causality}"
    assert v.variability in ("fixed", "tunable"), f"{name}: variability {v.variability}"
    assert v.type == typ, f"{name}: type {v.type}, expected {typ}"
    assert v.start is not None, f"{name}: a parameter needs a start value"
    if isinstance(default, str):
        assert parse_start(v) == default, f"{name}: default {v.start!r}"
    elif default is not None:
        assert parse_start(v) == pytest.approx(default, rel=1e-12), f"{name}: default {v.start}"
    check_unit(model_description, v, unit)


@pytest.mark.parametrize("name", scenes.OUTPUTS)
def test_outputs(model_description, variables, name):
    assert name in variables, f"output {name} missing"
    v = variables[name]
    assert (v.type, v.causality) == ("Real", "output"), name
    assert v.variability == "continuous", f"{name}: variability {v.variability}"
    assert v.start is None, f"{name}: a calculated output has no start value"
    check_unit(model_description, v, OUTPUT_UNITS[name])


def test_model_structure_lists_exactly_the_outputs(model_description):
    md = model_description
    declared = [u.variable.name for u in md.outputs]
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    assert declared == outputs, "<Outputs> must list every output, in the order of ModelVariables"
    initial = {u.variable.name for u in md.initialUnknowns}
    assert set(outputs) <= initial, "every output must be an InitialUnknown"
