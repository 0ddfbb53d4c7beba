//! VTK frames for ParaView (`record.vtk_interval`): `vtk/frame_NNNNN.vtp`, XML PolyData, and
//! `run.pvd`, the collection that gives each frame its time.
//!
//! A frame holds the elements as vertices, with the point data `radius` (m), `velocity` (m/s, a
//! 3-vector with z = 0) and `spin` (rad/s), and the pressing pairs as lines between the two
//! centres, with the cell data `normal_force` (N) and `branch` (0 apart, 1 reloading, 2 elastic,
//! 3 plastic; eqs. 2–5). Vertices come first among the cells, so a cell array holds a value for
//! them too (0). In ParaView: open `run.pvd`, colour by `normal_force`, and apply "Tube" or
//! raise the line width to see the force chains; "Glyph" (sphere, scaled by `radius`) shows the
//! elements. Written by hand: the format is a few lines of XML. The one crate checked, `vtkio`,
//! has had no stable release since 0.6.3 (March 2021; 0.7.0-rc1 in July 2024, per lib.rs) and
//! would bring a parser and a document model for what is written here in one function.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::contact::law::Branch;
use crate::engine::Core;
use crate::run::checkpoint::{decode, encode};
use crate::run::{Context, Observer, OutputError, Summary};

/// Writes a frame every `interval` of simulated time, and the collection at the end.
pub struct VtkFrames {
    dir: PathBuf,
    every: u64,
    frames: Vec<(f64, String)>,
}

impl VtkFrames {
    /// Frames into `dir/vtk/` every `interval` (s) at time step `dt`, at least every step.
    pub fn new(dir: &Path, interval: f64, dt: f64) -> Self {
        VtkFrames {
            dir: dir.to_path_buf(),
            every: ((interval / dt).round() as u64).max(1),
            frames: Vec::new(),
        }
    }

    fn write_frame(&mut self, core: &Core) -> Result<(), OutputError> {
        let folder = self.dir.join("vtk");
        if self.frames.is_empty() {
            std::fs::create_dir_all(&folder).map_err(|e| OutputError::new(&folder, e))?;
        }
        let name = format!("frame_{:05}.vtp", self.frames.len());
        let path = folder.join(&name);
        std::fs::write(&path, frame(core)).map_err(|e| OutputError::new(&path, e))?;
        self.frames.push((core.time(), format!("vtk/{name}")));
        Ok(())
    }
}

/// Space-separated values.
fn joined(values: impl Iterator<Item = String>) -> String {
    values.collect::<Vec<_>>().join(" ")
}

/// One frame as XML.
fn frame(core: &Core) -> String {
    let n = core.len();
    let contacts: Vec<_> = core
        .pairs()
        .iter()
        .filter(|p| p.normal_force > 0.0)
        .collect();
    let radius = core.law().radius();
    let mut xml = String::new();
    let _ = write!(
        xml,
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" \
         byte_order=\"LittleEndian\">\n<PolyData>\n<Piece NumberOfPoints=\"{n}\" \
         NumberOfVerts=\"{n}\" NumberOfLines=\"{}\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n",
        contacts.len()
    );
    let points = joined((0..n).map(|k| {
        let [x, y] = core.position(k);
        format!("{x} {y} 0")
    }));
    let _ = write!(
        xml,
        "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">{points}\
         </DataArray></Points>\n<PointData>\n"
    );
    let radii = joined((0..n).map(|_| radius.to_string()));
    let velocities = joined((0..n).map(|k| {
        let [u, v] = core.velocity(k);
        format!("{u} {v} 0")
    }));
    let spins = joined((0..n).map(|k| core.spin(k).to_string()));
    let _ = write!(
        xml,
        "<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">{radii}</DataArray>\n\
         <DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" \
         format=\"ascii\">{velocities}</DataArray>\n\
         <DataArray type=\"Float64\" Name=\"spin\" format=\"ascii\">{spins}</DataArray>\n\
         </PointData>\n"
    );
    let forces = joined(
        (0..n)
            .map(|_| "0".to_string())
            .chain(contacts.iter().map(|p| p.normal_force.to_string())),
    );
    let branches = joined(
        (0..n)
            .map(|_| "0".to_string())
            .chain(contacts.iter().map(|p| {
                match p.branch {
                    Branch::Apart => "0",
                    Branch::Reloading => "1",
                    Branch::Elastic => "2",
                    Branch::Plastic => "3",
                }
                .to_string()
            })),
    );
    let _ = write!(
        xml,
        "<CellData>\n<DataArray type=\"Float64\" Name=\"normal_force\" format=\"ascii\">{forces}\
         </DataArray>\n<DataArray type=\"Int32\" Name=\"branch\" format=\"ascii\">{branches}\
         </DataArray>\n</CellData>\n"
    );
    let verts = joined((0..n).map(|k| k.to_string()));
    let vert_offsets = joined((1..=n).map(|k| k.to_string()));
    let _ = writeln!(
        xml,
        "<Verts><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">{verts}\
         </DataArray><DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">{vert_offsets}\
         </DataArray></Verts>"
    );
    let lines = joined(contacts.iter().map(|p| format!("{} {}", p.i, p.j)));
    let line_offsets = joined((1..=contacts.len()).map(|k| (2 * k).to_string()));
    let _ = write!(
        xml,
        "<Lines><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">{lines}\
         </DataArray><DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">{line_offsets}\
         </DataArray></Lines>\n</Piece>\n</PolyData>\n</VTKFile>\n"
    );
    xml
}

impl Observer for VtkFrames {
    fn row(&mut self, row: &super::record::Row, core: &Core) -> Result<(), OutputError> {
        // The first row is the initial state: frame 0.
        if self.frames.is_empty() && row.t == 0.0 {
            self.write_frame(core)?;
        }
        Ok(())
    }

    fn step(&mut self, core: &Core) -> Result<(), OutputError> {
        if core.steps().is_multiple_of(self.every) {
            self.write_frame(core)?;
        }
        Ok(())
    }

    fn save(&mut self) -> Result<Vec<u8>, OutputError> {
        Ok(encode(&self.frames))
    }

    /// Takes back the frames written before the checkpoint and removes those written after.
    fn resume(&mut self, _run: &Context, saved: &[u8]) -> Result<(), OutputError> {
        let folder = self.dir.join("vtk");
        self.frames = decode(saved, &folder)?;
        let Ok(entries) = std::fs::read_dir(&folder) else {
            return Ok(());
        };
        for entry in entries.flatten() {
            let later = entry
                .file_name()
                .to_str()
                .and_then(|n| n.strip_prefix("frame_")?.strip_suffix(".vtp")?.parse().ok())
                .is_some_and(|index: usize| index >= self.frames.len());
            if later {
                std::fs::remove_file(entry.path())
                    .map_err(|e| OutputError::new(&entry.path(), e))?;
            }
        }
        Ok(())
    }

    fn finish(&mut self, _run: &Context, _summary: &Summary) -> Result<(), OutputError> {
        let mut pvd = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n",
        );
        for (time, file) in &self.frames {
            let _ = writeln!(
                pvd,
                "<DataSet timestep=\"{time}\" part=\"0\" file=\"{file}\"/>"
            );
        }
        pvd.push_str("</Collection>\n</VTKFile>\n");
        let path = self.dir.join("run.pvd");
        std::fs::write(&path, pvd).map_err(|e| OutputError::new(&path, e))
    }
}
