//! VTK output (feature `vtk`): one XML unstructured-grid file (`.vtu`) per
//! snapshot, each particle a vertex cell with its state as point data, and
//! a ParaView collection (`.pvd`) indexing the snapshots by time. Written
//! through the `vtkio` crate. In a distributed run every rank writes its own
//! particles as a piece, and rank 0 a parallel master file (`.pvtu`) that
//! lists the pieces ([`VtkSeries::pieces`]): ParaView opens the master as
//! one grid.

use super::OutputError;
use crate::integrator::{Observer, StepInfo};
use crate::particles::ParticleSystem;
use crate::real::{Real, to_f64};
use std::path::{Path, PathBuf};
/// The `vtkio` crate, whose [`Vtk`] model [`grid`] returns: read files back
/// with `vtkio::Vtk::import` (and a master's pieces with `load_all_pieces`).
pub use vtkio;
use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataArray, DataSet, UnstructuredGridPiece, Version,
    VertexNumbers, Vtk,
};

/// The fluid of `sys` as a VTK unstructured grid: positions (padded to 3D),
/// and point data `rho`, `velocity` (3 components), `p`, `e`, `m`, `h`, `id`.
pub fn grid<const D: usize, T: Real>(sys: &ParticleSystem<D, T>, title: &str) -> Vtk {
    let n = sys.len();
    let three = |v: &nalgebra::SVector<T, D>| -> [f64; 3] {
        let mut out = [0.0; 3];
        for k in 0..D {
            out[k] = to_f64(v[k]);
        }
        out
    };
    let points: Vec<f64> = sys.positions().iter().flat_map(three).collect();
    let velocity: Vec<f64> = sys.velocities().iter().flat_map(three).collect();
    let scalars = |name: &str, values: &[T]| {
        Attribute::DataArray(
            DataArray::scalars(name, 1).with_data(values.iter().map(|&v| to_f64(v)).collect::<Vec<f64>>()),
        )
    };
    let data = Attributes {
        point: vec![
            scalars("rho", sys.densities()),
            Attribute::DataArray(DataArray::vectors("velocity").with_data(velocity)),
            scalars("p", sys.pressures()),
            scalars("e", sys.internal_energies()),
            scalars("m", sys.masses()),
            scalars("h", sys.smoothing_lengths()),
            Attribute::DataArray(DataArray::scalars("id", 1).with_data(sys.ids().to_vec())),
        ],
        cell: Vec::new(),
    };
    let cells = Cells {
        cell_verts: VertexNumbers::XML { connectivity: (0..n as u64).collect(), offsets: (1..=n as u64).collect() },
        types: vec![CellType::Vertex; n],
    };
    Vtk {
        version: Version::Auto,
        title: title.to_string(),
        byte_order: ByteOrder::LittleEndian,
        data: DataSet::inline(UnstructuredGridPiece { points: points.into(), cells, data }),
        file_path: None,
    }
}

/// Writes the fluid of `sys` to `path` (a `.vtu` file).
pub fn write_vtu<const D: usize, T: Real>(
    sys: &ParticleSystem<D, T>,
    path: impl AsRef<Path>,
) -> Result<(), OutputError> {
    let path = path.as_ref();
    grid(sys, "contact-sph").export(path).map_err(|e| OutputError {
        path: path.display().to_string(),
        kind: match &e {
            vtkio::Error::IO(io) => io.kind(),
            _ => std::io::ErrorKind::Other,
        },
        message: e.to_string(),
    })
}

/// A series of snapshots in a directory: `NAME_NNNNN.vtu`, one every
/// `every` steps (and one with [`VtkSeries::write`] whenever asked), and
/// `NAME.pvd` listing them by time, rewritten after each snapshot so that
/// an interrupted run leaves a readable series.
///
/// # Pieces of a distributed run
/// [`VtkSeries::pieces`] makes rank `rank` of `ranks` write its own
/// particles to `NAME_NNNNN_rRRRR.vtu` at each snapshot (no rank gathers the
/// others'); rank 0 also writes `NAME_NNNNN.pvtu`, the parallel master
/// file listing the `ranks` pieces, and `NAME.pvd` indexing the masters.
/// Every rank must write the same snapshots (an [`Observer`] called at
/// every step of a distributed run does).
#[derive(Clone, Debug)]
pub struct VtkSeries {
    dir: PathBuf,
    name: String,
    every: u64,
    times: Vec<(f64, String)>,
    /// This rank and the number of ranks, when writing pieces.
    piece: Option<(usize, usize)>,
}

impl VtkSeries {
    /// A series `dir/name_NNNNN.vtu` with an index `dir/name.pvd`; the
    /// directory is created if needed.
    pub fn new(dir: impl Into<PathBuf>, name: &str, every: u64) -> Result<Self, OutputError> {
        let dir = dir.into();
        std::fs::create_dir_all(&dir).map_err(|e| OutputError::io(&dir, &e))?;
        Ok(Self { dir, name: name.to_string(), every: every.max(1), times: Vec::new(), piece: None })
    }

    /// The series of rank `rank` of a distributed run of `ranks` ranks:
    /// its own pieces, and on rank 0 the master files and the index (see
    /// the type's docs). `rank` must be below `ranks`.
    pub fn pieces(
        dir: impl Into<PathBuf>,
        name: &str,
        every: u64,
        rank: usize,
        ranks: usize,
    ) -> Result<Self, OutputError> {
        let dir = dir.into();
        if rank >= ranks {
            let message = format!("rank {rank} of {ranks} ranks");
            return Err(OutputError {
                path: dir.display().to_string(),
                kind: std::io::ErrorKind::InvalidInput,
                message,
            });
        }
        Ok(Self { piece: Some((rank, ranks)), ..Self::new(dir, name, every)? })
    }

    /// Snapshots written so far.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Whether none was written yet.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// Writes a snapshot of `sys` at time `time`, and the index.
    /// With [`VtkSeries::pieces`], this rank's piece (and on rank 0 the
    /// master file and the index).
    pub fn write<const D: usize, T: Real>(&mut self, sys: &ParticleSystem<D, T>, time: f64) -> Result<(), OutputError> {
        let stem = format!("{}_{:05}", self.name, self.times.len());
        let Some((rank, ranks)) = self.piece else {
            let file = format!("{stem}.vtu");
            write_vtu(sys, self.dir.join(&file))?;
            self.times.push((time, file));
            return self.write_index();
        };
        write_vtu(sys, self.dir.join(piece_file(&stem, rank)))?;
        let master = format!("{stem}.pvtu");
        self.times.push((time, master.clone()));
        if rank > 0 {
            return Ok(());
        }
        let path = self.dir.join(&master);
        std::fs::write(&path, master_file(&stem, ranks)).map_err(|e| OutputError::io(&path, &e))?;
        self.write_index()
    }

    fn write_index(&self) -> Result<(), OutputError> {
        let path = self.dir.join(format!("{}.pvd", self.name));
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
        );
        for (t, file) in &self.times {
            s.push_str(&format!("    <DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{file}\"/>\n"));
        }
        s.push_str("  </Collection>\n</VTKFile>\n");
        std::fs::write(&path, s).map_err(|e| OutputError::io(&path, &e))
    }
}

/// Rank `rank`'s piece of snapshot `stem`.
fn piece_file(stem: &str, rank: usize) -> String {
    format!("{stem}_r{rank:04}.vtu")
}

/// The parallel master file of snapshot `stem` over `ranks` pieces: the
/// arrays [`grid`] writes, by name, type and components, and the pieces.
fn master_file(stem: &str, ranks: usize) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <PUnstructuredGrid GhostLevel=\"0\">\n    <PPointData>\n",
    );
    for (name, kind, components) in POINT_ARRAYS {
        s.push_str(&format!(
            "      <PDataArray type=\"{kind}\" Name=\"{name}\" NumberOfComponents=\"{components}\"/>\n"
        ));
    }
    s.push_str("    </PPointData>\n    <PPoints>\n      <PDataArray type=\"Float64\" NumberOfComponents=\"3\"/>\n    </PPoints>\n");
    for rank in 0..ranks {
        s.push_str(&format!("    <Piece Source=\"{}\"/>\n", piece_file(stem, rank)));
    }
    s.push_str("  </PUnstructuredGrid>\n</VTKFile>\n");
    s
}

/// The point data of [`grid`]: name, VTK type, components.
const POINT_ARRAYS: [(&str, &str, usize); 7] = [
    ("rho", "Float64", 1),
    ("velocity", "Float64", 3),
    ("p", "Float64", 1),
    ("e", "Float64", 1),
    ("m", "Float64", 1),
    ("h", "Float64", 1),
    ("id", "UInt64", 1),
];

impl<const D: usize, T: Real> Observer<D, T> for VtkSeries {
    fn observe(&mut self, sys: &ParticleSystem<D, T>, info: &StepInfo) -> Result<(), OutputError> {
        if info.step.is_multiple_of(self.every) { self.write(sys, info.time) } else { Ok(()) }
    }
}
