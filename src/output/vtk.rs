//! VTK XML writers (VTK file formats, "XML File Formats": `UnstructuredGrid` `.vtu` and the
//! ParaView `Collection` `.pvd`), ASCII, with nothing but plain linear cells so that every
//! reader takes them (ParaView, VisIt, meshio, pyvista).
//!
//! Every file is written to `<name>.tmp` first and then renamed over `<name>`, so a reader (or
//! a crash) never sees half a file.

use super::sample::{LiquidSampler, SampledLiquid};
use crate::tank::TankShape;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

/// VTK cell type numbers.
pub const VTK_TRIANGLE: u8 = 5;
pub const VTK_QUAD: u8 = 9;
pub const VTK_HEXAHEDRON: u8 = 12;

/// Writes a file through `<path>.tmp` and a rename.
pub fn write_atomically(
    path: &Path,
    body: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>,
) -> io::Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = std::path::PathBuf::from(tmp);
    let file = File::create(&tmp)?;
    let mut w = BufWriter::with_capacity(1 << 16, file);
    body(&mut w)?;
    w.flush()?;
    drop(w);
    std::fs::rename(&tmp, path)
}

fn header(w: &mut impl Write) -> io::Result<()> {
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(w, "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">")?;
    writeln!(w, "  <UnstructuredGrid>")
}

fn footer(w: &mut impl Write) -> io::Result<()> {
    writeln!(w, "    </Piece>")?;
    writeln!(w, "  </UnstructuredGrid>")?;
    writeln!(w, "</VTKFile>")
}

/// A Float64 array of 3-vectors, `digits` significant digits after the point.
fn vectors(
    w: &mut impl Write,
    name: Option<&str>,
    data: &[[f64; 3]],
    digits: usize,
) -> io::Result<()> {
    match name {
        Some(n) => writeln!(w, "        <DataArray type=\"Float64\" Name=\"{n}\" NumberOfComponents=\"3\" format=\"ascii\">")?,
        None => writeln!(w, "        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">")?,
    }
    for p in data {
        writeln!(w, "{:.d$e} {:.d$e} {:.d$e}", p[0], p[1], p[2], d = digits)?;
    }
    writeln!(w, "        </DataArray>")
}

fn scalars(w: &mut impl Write, name: &str, data: &[f64], digits: usize) -> io::Result<()> {
    writeln!(w, "        <DataArray type=\"Float64\" Name=\"{name}\" format=\"ascii\">")?;
    for chunk in data.chunks(8) {
        for (i, x) in chunk.iter().enumerate() {
            if i > 0 {
                w.write_all(b" ")?;
            }
            write!(w, "{x:.digits$e}")?;
        }
        w.write_all(b"\n")?;
    }
    writeln!(w, "        </DataArray>")
}

fn integers(
    w: &mut impl Write,
    vtk_type: &str,
    name: &str,
    data: impl Iterator<Item = u64>,
) -> io::Result<()> {
    writeln!(w, "        <DataArray type=\"{vtk_type}\" Name=\"{name}\" format=\"ascii\">")?;
    for (i, x) in data.enumerate() {
        if i > 0 {
            w.write_all(if i % 16 == 0 { b"\n" } else { b" " })?;
        }
        write!(w, "{x}")?;
    }
    writeln!(w, "\n        </DataArray>")
}

fn cells(w: &mut impl Write, connectivity: &[Vec<usize>], types: &[u8]) -> io::Result<()> {
    writeln!(w, "      <Cells>")?;
    integers(w, "Int64", "connectivity", connectivity.iter().flatten().map(|&i| i as u64))?;
    integers(
        w,
        "Int64",
        "offsets",
        connectivity.iter().scan(0u64, |end, c| {
            *end += c.len() as u64;
            Some(*end)
        }),
    )?;
    integers(w, "UInt8", "types", types.iter().map(|&t| u64::from(t)))?;
    writeln!(w, "      </Cells>")
}

/// Writes the sampled liquid as a `.vtu` (tank-frame points, point data `velocity` (world),
/// `relativeVelocity` (tank frame), `J`, `pressure` \[Pa\], `worldPosition`; cell data
/// `element`; field data `TimeValue`, `tankPosition`, `tankRotation`).
pub fn write_liquid(
    w: &mut impl Write,
    sampler: &LiquidSampler,
    liquid: &SampledLiquid,
) -> io::Result<()> {
    header(w)?;
    writeln!(w, "    <FieldData>")?;
    writeln!(w, "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{:?}</DataArray>", liquid.time)?;
    let [px, py, pz] = liquid.tank_position;
    writeln!(
        w,
        "      <DataArray type=\"Float64\" Name=\"tankPosition\" NumberOfComponents=\"3\" NumberOfTuples=\"1\" format=\"ascii\">{px:?} {py:?} {pz:?}</DataArray>"
    )?;
    let rotation: Vec<String> =
        liquid.tank_rotation.iter().flatten().map(|x| format!("{x:?}")).collect();
    writeln!(
        w,
        "      <DataArray type=\"Float64\" Name=\"tankRotation\" NumberOfComponents=\"9\" NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>",
        rotation.join(" ")
    )?;
    writeln!(w, "    </FieldData>")?;
    writeln!(
        w,
        "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">",
        sampler.point_count(),
        sampler.cell_count()
    )?;
    writeln!(w, "      <PointData Scalars=\"pressure\" Vectors=\"velocity\">")?;
    vectors(w, Some("velocity"), &liquid.velocity, 6)?;
    vectors(w, Some("relativeVelocity"), &liquid.relative_velocity, 6)?;
    scalars(w, "J", &liquid.jacobian, 8)?;
    scalars(w, "pressure", &liquid.pressure, 6)?;
    vectors(w, Some("worldPosition"), &liquid.world_positions, 10)?;
    writeln!(w, "      </PointData>")?;
    writeln!(w, "      <CellData Scalars=\"element\">")?;
    integers(
        w,
        "Int32",
        "element",
        (0..sampler.cell_count()).map(|c| sampler.cell_element(c) as u64),
    )?;
    writeln!(w, "      </CellData>")?;
    writeln!(w, "      <Points>")?;
    vectors(w, None, &liquid.points, 10)?;
    writeln!(w, "      </Points>")?;
    let connectivity: Vec<Vec<usize>> =
        (0..sampler.cell_count()).map(|c| sampler.cell(c).to_vec()).collect();
    cells(w, &connectivity, &vec![VTK_HEXAHEDRON; connectivity.len()])?;
    footer(w)
}

/// A triangulated/quadrilateral surface: points and cells (point numbers), with a `part`
/// number per cell.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Surface {
    pub points: Vec<[f64; 3]>,
    pub cells: Vec<Vec<usize>>,
    pub parts: Vec<u8>,
}

/// Parts of the tank surface (cell data `part`).
pub const PART_CYLINDER: u8 = 0;
pub const PART_REAR_END: u8 = 1;
pub const PART_FRONT_END: u8 = 2;

/// Points around the tank circumference in [`tank_surface`].
pub const TANK_SEGMENTS: usize = 72;

/// The tank's inner surface in the tank frame: the cylinder y² + z² = R², |x| ≤ L/2, in quads
/// (72 around, about 0.5 m long), and the two ends: flat discs (triangle fans about the axis)
/// or semi-ellipsoidal heads x = ±(L/2 + a√(1 − ρ²)) (12 rings of quads and a fan at the pole).
/// Cell data `part`: 0 cylinder, 1 rear end (x < 0), 2 front end.
pub fn tank_surface(shape: &TankShape) -> Surface {
    let n = TANK_SEGMENTS;
    let r = shape.radius;
    let half = shape.half_length;
    let axial = ((2.0 * half / 0.5).ceil() as usize).clamp(1, 400);
    let mut s = Surface::default();
    let ring = |s: &mut Surface, x: f64, radius: f64| -> usize {
        let first = s.points.len();
        for m in 0..n {
            let theta = 2.0 * std::f64::consts::PI * m as f64 / n as f64;
            s.points.push([x, radius * theta.cos(), radius * theta.sin()]);
        }
        first
    };
    let quads = |s: &mut Surface, a: usize, b: usize, part: u8| {
        for m in 0..n {
            let m1 = (m + 1) % n;
            s.cells.push(vec![a + m, b + m, b + m1, a + m1]);
            s.parts.push(part);
        }
    };
    let fan = |s: &mut Surface, a: usize, centre: usize, part: u8| {
        for m in 0..n {
            s.cells.push(vec![a + m, a + (m + 1) % n, centre]);
            s.parts.push(part);
        }
    };
    // cylinder, from x = -L/2 to +L/2
    let rear = ring(&mut s, -half, r);
    let mut previous = rear;
    if half > 0.0 {
        for i in 1..=axial {
            let x = -half + 2.0 * half * i as f64 / axial as f64;
            let next = ring(&mut s, x, r);
            quads(&mut s, previous, next, PART_CYLINDER);
            previous = next;
        }
    }
    let front = previous;
    // ends
    for (edge, sign, part) in [(rear, -1.0, PART_REAR_END), (front, 1.0, PART_FRONT_END)] {
        if shape.head_depth <= 0.0 {
            let centre = s.points.len();
            s.points.push([sign * half, 0.0, 0.0]);
            fan(&mut s, edge, centre, part);
        } else {
            const RINGS: usize = 12;
            let mut previous = edge;
            for k in 1..RINGS {
                let phi = 0.5 * std::f64::consts::PI * k as f64 / RINGS as f64;
                let next =
                    ring(&mut s, sign * (half + shape.head_depth * phi.sin()), r * phi.cos());
                quads(&mut s, previous, next, part);
                previous = next;
            }
            let pole = s.points.len();
            s.points.push([sign * (half + shape.head_depth), 0.0, 0.0]);
            fan(&mut s, previous, pole, part);
        }
    }
    // outward normals: the surface is star-shaped about the axis (cylinder) and about the
    // origin (ends), so a cell whose Newell normal points towards them is reversed
    for (cell, &part) in s.cells.iter_mut().zip(&s.parts) {
        let mut normal = [0.0; 3];
        let mut centre = [0.0; 3];
        for (i, &a) in cell.iter().enumerate() {
            let p = s.points[a];
            let q = s.points[cell[(i + 1) % cell.len()]];
            normal[0] += (p[1] - q[1]) * (p[2] + q[2]);
            normal[1] += (p[2] - q[2]) * (p[0] + q[0]);
            normal[2] += (p[0] - q[0]) * (p[1] + q[1]);
            for k in 0..3 {
                centre[k] += p[k] / cell.len() as f64;
            }
        }
        if part == PART_CYLINDER {
            centre[0] = 0.0;
        }
        if normal[0] * centre[0] + normal[1] * centre[1] + normal[2] * centre[2] < 0.0 {
            cell.reverse();
        }
    }
    s
}

/// Writes a surface as a `.vtu` (cell data `part`).
pub fn write_surface(w: &mut impl Write, surface: &Surface) -> io::Result<()> {
    header(w)?;
    writeln!(
        w,
        "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">",
        surface.points.len(),
        surface.cells.len()
    )?;
    writeln!(w, "      <CellData Scalars=\"part\">")?;
    integers(w, "Int32", "part", surface.parts.iter().map(|&p| u64::from(p)))?;
    writeln!(w, "      </CellData>")?;
    writeln!(w, "      <Points>")?;
    vectors(w, None, &surface.points, 10)?;
    writeln!(w, "      </Points>")?;
    let types: Vec<u8> =
        surface.cells.iter().map(|c| if c.len() == 3 { VTK_TRIANGLE } else { VTK_QUAD }).collect();
    cells(w, &surface.cells, &types)?;
    footer(w)
}

/// Writes a ParaView collection of (time, file name relative to the .pvd) entries.
pub fn write_collection(w: &mut impl Write, entries: &[(f64, String)]) -> io::Result<()> {
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(w, "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">")?;
    writeln!(w, "  <Collection>")?;
    for (time, file) in entries {
        writeln!(
            w,
            "    <DataSet timestep=\"{time:?}\" group=\"\" part=\"0\" file=\"{}\"/>",
            escape(file)
        )?;
    }
    writeln!(w, "  </Collection>")?;
    writeln!(w, "</VTKFile>")
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('"', "&quot;").replace('<', "&lt;").replace('>', "&gt;")
}

/// Writes the sampled liquid to a `.vtu` file.
pub fn write_liquid_file(
    path: &Path,
    sampler: &LiquidSampler,
    liquid: &SampledLiquid,
) -> io::Result<()> {
    write_atomically(path, |w| write_liquid(w, sampler, liquid))
}

/// Writes the tank surface (tank frame) to a `.vtu` file.
pub fn write_tank_file(path: &Path, shape: &TankShape) -> io::Result<()> {
    let surface = tank_surface(shape);
    write_atomically(path, |w| write_surface(w, &surface))
}

/// Writes a `.pvd` collection file.
pub fn write_collection_file(path: &Path, entries: &[(f64, String)]) -> io::Result<()> {
    write_atomically(path, |w| write_collection(w, entries))
}
