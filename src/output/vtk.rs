//! VTK frames for ParaView (`record.vtk_interval`): three XML PolyData files per frame in
//! `vtk/`, and `run.pvd`, the collection that gives each frame its time and each file its
//! part, so that no array carries values for cells it does not describe:
//!
//! | part | file | geometry | arrays |
//! |---|---|---|---|
//! | 0 | `elements_NNNNN.vtp` | the centres, a vertex each | point data `id`, `radius` (m), `velocity` (m/s, 3-vector, z = 0), `angle` (rad), `spin` (rad/s), `force` (N, the total of the last force pass, 3-vector) |
//! | 1 | `contacts_NNNNN.vtp` | the centres, a line per pressing pair | cell data `i`, `j`, `normal_force`, `shear_force` (N), `approach`, `max_approach`, `residual_approach` (m: δ, δ_m, δ_k of eqs. 1–6, the law's history otherwise), `branch` (0 apart, 1 reloading, 2 elastic, 3 plastic) |
//! | 2 | `box_NNNNN.vtp` | the four planes as lines | cell data `plane` (0 left, 1 right, 2 floor, 3 piston) |
//!
//! `record.vtk_format = "binary"` (the default) writes every array zlib-compressed in one
//! appended raw block (`header_type="UInt64"`, `compressor="vtkZLibDataCompressor"`: a header
//! of the block count, the block's size, the last block's size and the compressed size, then
//! the compressed bytes), `"ascii"` as text. In ParaView: open `run.pvd`, colour the contacts
//! by `normal_force`, apply "Tube" for the force chains and "Glyph" (sphere, scaled by
//! `radius`) to the elements. Written by hand: the format is a few tags; the one crate checked,
//! `vtkio`, has had no stable release since 0.6.3 (March 2021).

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

use flate2::write::ZlibEncoder;
use flate2::Compression;

use super::pair_history::branch_code;
use super::snapshots::{file_name, Snapshot, Snapshots};
use crate::engine::Core;
use crate::run::OutputError;
use crate::scene::VtkFormat;

/// The VTK format of the frames, for a box of `width` (m).
pub struct Vtk {
    /// The box's width (m).
    pub width: f64,
    /// Binary or text.
    pub format: VtkFormat,
}

/// The VTK frames: [`Vtk`] under the frames' cadence.
pub type VtkFrames = Snapshots<Vtk>;

impl Snapshot for Vtk {
    const PARTS: &'static [&'static str] = &["elements", "contacts", "box"];
    const EXTENSION: &'static str = "vtp";

    fn files(&self, core: &Core) -> Vec<Vec<u8>> {
        vec![
            elements(core, self.format),
            contacts(core, self.format),
            planes(core, self.width, self.format),
        ]
    }

    /// `run.pvd`: each frame's time and each of its files' part.
    fn index(&self, run_dir: &Path, times: &[f64]) -> Result<(), OutputError> {
        let mut pvd = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n",
        );
        for (index, time) in times.iter().enumerate() {
            for (part, name) in Self::PARTS.iter().enumerate() {
                let _ = writeln!(
                    pvd,
                    "<DataSet timestep=\"{time}\" part=\"{part}\" file=\"vtk/{}\"/>",
                    file_name::<Self>(name, index)
                );
            }
        }
        pvd.push_str("</Collection>\n</VTKFile>\n");
        let path = run_dir.join("run.pvd");
        std::fs::write(&path, pvd).map_err(|e| OutputError::new(&path, e))
    }
}

/// One PolyData file: its piece's XML, and the appended block of its binary arrays.
struct PolyData {
    format: VtkFormat,
    xml: String,
    appended: Vec<u8>,
}

/// A number as the file writes it: its little-endian bytes, or its shortest text.
trait Value: Copy + std::fmt::Display {
    const TYPE: &'static str;
    fn bytes(self, into: &mut Vec<u8>);
}

impl Value for f64 {
    const TYPE: &'static str = "Float64";
    fn bytes(self, into: &mut Vec<u8>) {
        into.extend_from_slice(&self.to_le_bytes());
    }
}

impl Value for i64 {
    const TYPE: &'static str = "Int64";
    fn bytes(self, into: &mut Vec<u8>) {
        into.extend_from_slice(&self.to_le_bytes());
    }
}

impl Value for i32 {
    const TYPE: &'static str = "Int32";
    fn bytes(self, into: &mut Vec<u8>) {
        into.extend_from_slice(&self.to_le_bytes());
    }
}

impl PolyData {
    /// A piece of `points` points, `verts` vertices and `lines` lines.
    fn new(format: VtkFormat, points: usize, verts: usize, lines: usize) -> Self {
        let mut xml = String::new();
        let _ = writeln!(
            xml,
            "<Piece NumberOfPoints=\"{points}\" NumberOfVerts=\"{verts}\" \
             NumberOfLines=\"{lines}\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">"
        );
        PolyData {
            format,
            xml,
            appended: Vec::new(),
        }
    }

    /// Opens or closes a section (`<Points>`, `</CellData>`).
    fn tag(&mut self, tag: &str) {
        let _ = writeln!(self.xml, "<{tag}>");
    }

    /// A data array of `components` values per tuple.
    fn array<T: Value>(&mut self, name: &str, components: usize, values: &[T]) {
        let name = match name {
            "" => String::new(),
            name => format!(" Name=\"{name}\""),
        };
        let head = format!(
            "<DataArray type=\"{}\"{name} NumberOfComponents=\"{components}\"",
            T::TYPE
        );
        match self.format {
            VtkFormat::Ascii => {
                let text: Vec<String> = values.iter().map(|v| v.to_string()).collect();
                let _ = writeln!(
                    self.xml,
                    "{head} format=\"ascii\">{}</DataArray>",
                    text.join(" ")
                );
            }
            VtkFormat::Binary => {
                let _ = writeln!(
                    self.xml,
                    "{head} format=\"appended\" offset=\"{}\"/>",
                    self.appended.len()
                );
                let mut raw = Vec::with_capacity(values.len() * 8);
                for &value in values {
                    value.bytes(&mut raw);
                }
                self.appended.extend(compressed_block(&raw));
            }
        }
    }

    /// The whole file.
    fn finish(mut self) -> Vec<u8> {
        self.xml.push_str("</Piece>\n</PolyData>\n");
        let compressor = match self.format {
            VtkFormat::Binary => " compressor=\"vtkZLibDataCompressor\"",
            VtkFormat::Ascii => "",
        };
        let mut file = format!(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" \
             byte_order=\"LittleEndian\" header_type=\"UInt64\"{compressor}>\n<PolyData>\n"
        )
        .into_bytes();
        file.extend(self.xml.bytes());
        if self.format == VtkFormat::Binary {
            file.extend(b"<AppendedData encoding=\"raw\">\n_");
            file.extend(&self.appended);
            file.extend(b"\n</AppendedData>\n");
        }
        file.extend(b"</VTKFile>\n");
        file
    }
}

/// `raw` as one zlib block behind its UInt64 header: blocks, block size, last block's size,
/// compressed size (no block for no bytes).
fn compressed_block(raw: &[u8]) -> Vec<u8> {
    let mut block = Vec::new();
    if raw.is_empty() {
        for word in [0u64, 0, 0] {
            block.extend_from_slice(&word.to_le_bytes());
        }
        return block;
    }
    let mut encoder = ZlibEncoder::new(Vec::new(), Compression::default());
    encoder
        .write_all(raw)
        .expect("writing to memory does not fail");
    let compressed = encoder.finish().expect("writing to memory does not fail");
    let size = raw.len() as u64;
    for word in [1, size, size, compressed.len() as u64] {
        block.extend_from_slice(&word.to_le_bytes());
    }
    block.extend(compressed);
    block
}

/// The centres as 3D points.
fn centres(core: &Core, file: &mut PolyData) {
    let points: Vec<f64> = (0..core.len())
        .flat_map(|k| {
            let [x, y] = core.position(k);
            [x, y, 0.0]
        })
        .collect();
    file.tag("Points");
    file.array("", 3, &points);
    file.tag("/Points");
}

/// Connectivity and offsets of cells of `size` points each.
fn cells(file: &mut PolyData, kind: &str, connectivity: &[i64], size: usize) {
    let offsets: Vec<i64> = (1..=connectivity.len() / size)
        .map(|k| (k * size) as i64)
        .collect();
    file.tag(kind);
    file.array("connectivity", 1, connectivity);
    file.array("offsets", 1, &offsets);
    file.tag(&format!("/{kind}"));
}

fn elements(core: &Core, format: VtkFormat) -> Vec<u8> {
    let n = core.len();
    let mut file = PolyData::new(format, n, n, 0);
    centres(core, &mut file);
    let vectors = |of: &dyn Fn(usize) -> [f64; 2]| -> Vec<f64> {
        (0..n)
            .flat_map(|k| {
                let [x, y] = of(k);
                [x, y, 0.0]
            })
            .collect()
    };
    file.tag("PointData");
    file.array("id", 1, &(0..n as i64).collect::<Vec<_>>());
    let radii: Vec<f64> = (0..n).map(|k| core.radius_of(k)).collect();
    file.array("radius", 1, &radii);
    file.array("velocity", 3, &vectors(&|k| core.velocity(k)));
    file.array(
        "angle",
        1,
        &(0..n).map(|k| core.angle(k)).collect::<Vec<_>>(),
    );
    file.array("spin", 1, &(0..n).map(|k| core.spin(k)).collect::<Vec<_>>());
    file.array("force", 3, &vectors(&|k| core.force(k)));
    file.tag("/PointData");
    cells(&mut file, "Verts", &(0..n as i64).collect::<Vec<_>>(), 1);
    file.finish()
}

fn contacts(core: &Core, format: VtkFormat) -> Vec<u8> {
    let pressing: Vec<_> = core
        .pairs()
        .iter()
        .filter(|p| p.normal_force > 0.0)
        .collect();
    let mut file = PolyData::new(format, core.len(), 0, pressing.len());
    centres(core, &mut file);
    let column = |of: &dyn Fn(&crate::engine::pairs::Pair) -> f64| -> Vec<f64> {
        pressing.iter().map(|p| of(p)).collect()
    };
    let history: Vec<(f64, f64)> = pressing
        .iter()
        .map(|p| core.law().loading(&p.state))
        .collect();
    file.tag("CellData");
    file.array(
        "i",
        1,
        &pressing.iter().map(|p| i64::from(p.i)).collect::<Vec<_>>(),
    );
    file.array(
        "j",
        1,
        &pressing.iter().map(|p| i64::from(p.j)).collect::<Vec<_>>(),
    );
    file.array("normal_force", 1, &column(&|p| p.normal_force));
    file.array("shear_force", 1, &column(&|p| p.state.shear_force));
    file.array("approach", 1, &column(&|p| p.approach));
    file.array(
        "max_approach",
        1,
        &history.iter().map(|h| h.0).collect::<Vec<_>>(),
    );
    file.array(
        "residual_approach",
        1,
        &history.iter().map(|h| h.1).collect::<Vec<_>>(),
    );
    let branches: Vec<i32> = pressing.iter().map(|p| branch_code(p.branch)).collect();
    file.array("branch", 1, &branches);
    file.tag("/CellData");
    let ends: Vec<i64> = pressing
        .iter()
        .flat_map(|p| [i64::from(p.i), i64::from(p.j)])
        .collect();
    cells(&mut file, "Lines", &ends, 2);
    file.finish()
}

/// The left and right walls, the floor and the piston's face as lines between the box's
/// corners (0, 0), (W, 0), (W, Y), (0, Y).
fn planes(core: &Core, width: f64, format: VtkFormat) -> Vec<u8> {
    let top = core.piston().0;
    let mut file = PolyData::new(format, 4, 0, 4);
    file.tag("Points");
    let corners = [
        0.0, 0.0, 0.0, width, 0.0, 0.0, width, top, 0.0, 0.0, top, 0.0,
    ];
    file.array("", 3, &corners);
    file.tag("/Points");
    file.tag("CellData");
    file.array("plane", 1, &[0i32, 1, 2, 3]);
    file.tag("/CellData");
    cells(&mut file, "Lines", &[0, 3, 1, 2, 0, 1, 3, 2], 2);
    file.finish()
}
