//! Fluid blocks: their bounds and the particle positions that fill them.

use crate::error::SceneError;
use crate::schema::{Block, FieldInit, Overlap};
use crate::slots::InitialConditionModel;
use std::path::{Path, PathBuf};

/// Largest particle file read (bytes).
pub const MAX_PARTICLE_FILE_BYTES: u64 = 1 << 30;

/// Whether a lattice point belongs to a block.
type Inside = Box<dyn Fn(&[f64]) -> bool>;

impl Block {
    /// The name of the block's material, if it names one.
    pub fn material(&self) -> Option<&str> {
        match self {
            Block::Box { material, .. }
            | Block::Sphere { material, .. }
            | Block::Cylinder { material, .. }
            | Block::Particles { material, .. } => material.as_deref(),
        }
    }

    /// The block's initial-condition models, in the order they apply.
    pub fn initial(&self) -> &[InitialConditionModel] {
        match self {
            Block::Box { initial, .. }
            | Block::Sphere { initial, .. }
            | Block::Cylinder { initial, .. }
            | Block::Particles { initial, .. } => initial,
        }
    }

    /// What the block does where it overlaps an earlier block.
    pub fn overlap(&self) -> Overlap {
        match self {
            Block::Box { overlap, .. }
            | Block::Sphere { overlap, .. }
            | Block::Cylinder { overlap, .. }
            | Block::Particles { overlap, .. } => *overlap,
        }
    }

    /// The initial values the block gives model-owned fields, by field name.
    pub fn fields(&self) -> &std::collections::BTreeMap<String, FieldInit> {
        match self {
            Block::Box { fields, .. }
            | Block::Sphere { fields, .. }
            | Block::Cylinder { fields, .. }
            | Block::Particles { fields, .. } => fields,
        }
    }

    /// Bounding box (min, max) of the block's region; for a particle file, of its particles.
    pub fn bounds(&self, dim: usize, base: &Path) -> Result<(Vec<f64>, Vec<f64>), SceneError> {
        Ok(match self {
            Block::Box { min, max, .. } => (min.clone(), max.clone()),
            Block::Sphere { center, radius, .. } => (
                center.iter().map(|c| c - radius).collect(),
                center.iter().map(|c| c + radius).collect(),
            ),
            Block::Cylinder {
                base: b,
                radius,
                height,
                ..
            } => {
                let mut lo: Vec<f64> = b.iter().map(|c| c - radius).collect();
                let mut hi: Vec<f64> = b.iter().map(|c| c + radius).collect();
                lo[dim - 1] = b[dim - 1];
                hi[dim - 1] = b[dim - 1] + height;
                (lo, hi)
            }
            Block::Particles { file, .. } => {
                let pts = read_particle_file(&resolve(base, file), dim)?;
                let mut lo = vec![f64::INFINITY; dim];
                let mut hi = vec![f64::NEG_INFINITY; dim];
                for p in &pts {
                    for a in 0..dim {
                        lo[a] = lo[a].min(p[a]);
                        hi[a] = hi[a].max(p[a]);
                    }
                }
                (lo, hi)
            }
        })
    }

    /// An upper bound of the block's particle count, computed without creating them: the
    /// lattice points of its bounding box (or the lines of its file).
    pub fn estimate_count(&self, dx: f64, dim: usize, base: &Path) -> Result<f64, SceneError> {
        if let Block::Particles { file, .. } = self {
            return Ok(read_particle_file(&resolve(base, file), dim)?.len() as f64);
        }
        let (min, max) = self.bounds(dim, base)?;
        Ok((0..dim)
            .map(|a| ((max[a] - min[a]) / dx + 1e-9).floor().max(0.0))
            .product())
    }

    /// The particles of the block on the lattice of spacing `dx` (or from its file).
    pub fn seeds(&self, dx: f64, dim: usize, base: &Path) -> Result<Vec<Vec<f64>>, SceneError> {
        let inside: Inside = match self {
            Block::Box { .. } => Box::new(|_| true),
            Block::Sphere { center, radius, .. } => {
                let (c, r2) = (center.clone(), radius * radius);
                Box::new(move |x| {
                    x.iter()
                        .zip(&c)
                        .map(|(a, b)| (a - b) * (a - b))
                        .sum::<f64>()
                        < r2
                })
            }
            Block::Cylinder {
                base: b, radius, ..
            } => {
                let (c, r2) = (b.clone(), radius * radius);
                Box::new(move |x| {
                    x[..dim - 1]
                        .iter()
                        .zip(&c)
                        .map(|(a, b)| (a - b) * (a - b))
                        .sum::<f64>()
                        < r2
                })
            }
            Block::Particles { file, .. } => {
                return read_particle_file(&resolve(base, file), dim);
            }
        };
        let (min, max) = self.bounds(dim, base)?;
        let n: Vec<usize> = (0..dim)
            .map(|a| ((max[a] - min[a]) / dx + 1e-9).floor() as usize)
            .collect();
        let total: usize = n.iter().product();
        let mut out = Vec::with_capacity(total);
        for k in 0..total {
            let mut rest = k;
            let mut x = vec![0.0; dim];
            for a in 0..dim {
                let i = rest % n[a];
                rest /= n[a];
                x[a] = min[a] + (i as f64 + 0.5) * dx;
            }
            if inside(&x) {
                out.push(x);
            }
        }
        Ok(out)
    }
}

fn resolve(base: &Path, file: &str) -> PathBuf {
    let p = Path::new(file);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        base.join(p)
    }
}

/// The positions of a particle file, and their normals where the file has them.
pub type Points = (Vec<Vec<f64>>, Option<Vec<Vec<f64>>>);

/// Reads particle positions from a file of at most [`MAX_PARTICLE_FILE_BYTES`]: a PLY file
/// (`.ply`, ASCII or binary: the `x`, `y` (and `z`) properties of its `vertex` element) or
/// else CSV lines `x,y(,z)`, where a non-numeric first line is a header.
pub fn read_particle_file(path: &Path, dim: usize) -> Result<Vec<Vec<f64>>, SceneError> {
    Ok(read_points_with_normals(path, dim)?.0)
}

/// [`read_particle_file`] with each point's `nx`, `ny` (, `nz`), where the file has them:
/// the properties of a PLY file's vertices, or the columns of a CSV file whose header names
/// them (its positions then in the columns it names `x`, `y` (, `z`)). A wall model reads
/// them as it documents (mDBC: the vector from each wall particle to its ghost node).
pub fn read_points_with_normals(path: &Path, dim: usize) -> Result<Points, SceneError> {
    let field = format!("particle file {}", path.display());
    let is_ply = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ply"));
    let kind = if is_ply { "PLY" } else { "CSV" };
    let meta = std::fs::metadata(path).map_err(|e| {
        SceneError::invalid(
            &field,
            "unreadable",
            format!("a readable {kind} file ({e})"),
        )
    })?;
    if meta.len() > MAX_PARTICLE_FILE_BYTES {
        return Err(SceneError::invalid(
            &field,
            format!("{} bytes", meta.len()),
            format!("at most {MAX_PARTICLE_FILE_BYTES} bytes"),
        ));
    }
    let out = if is_ply {
        read_ply(path, dim, &field)?
    } else {
        read_csv(path, dim, &field)?
    };
    if out.0.is_empty() {
        return Err(SceneError::invalid(
            &field,
            "no particles",
            "at least one particle",
        ));
    }
    Ok(out)
}

fn read_ply(path: &Path, dim: usize, field: &str) -> Result<Points, SceneError> {
    use ply_rs_bw::parser::Parser;
    use ply_rs_bw::ply::{DefaultElement, Property};
    let mut file = std::fs::File::open(path).map_err(|e| {
        SceneError::invalid(field, "unreadable", format!("a readable PLY file ({e})"))
    })?;
    let ply = Parser::<DefaultElement>::new()
        .read_ply(&mut file)
        .map_err(|e| SceneError::invalid(field, "not a valid PLY file", format!("PLY ({e})")))?;
    let Some(vertices) = ply.payload.get("vertex") else {
        return Err(SceneError::invalid(
            field,
            "no `vertex` element",
            "a PLY file with a `vertex` element",
        ));
    };
    let vector = |names: [&str; 3]| -> Result<Vec<Vec<f64>>, SceneError> {
        vertices
            .iter()
            .enumerate()
            .map(|(i, v)| {
                names[..dim]
                    .iter()
                    .map(|name| {
                        let x = match v.get(*name) {
                            Some(Property::Float(x)) => f64::from(*x),
                            Some(Property::Double(x)) => *x,
                            _ => f64::NAN,
                        };
                        if x.is_finite() {
                            Ok(x)
                        } else {
                            Err(SceneError::invalid(
                                format!("{field}, vertex {i}"),
                                format!("{:?}", v.get(*name)),
                                format!("a finite float or double property `{name}`"),
                            ))
                        }
                    })
                    .collect()
            })
            .collect()
    };
    let pos = vector(["x", "y", "z"])?;
    let has_normals = vertices.first().is_some_and(|v| v.contains_key("nx"));
    let normals = if has_normals {
        Some(vector(["nx", "ny", "nz"])?)
    } else {
        None
    };
    Ok((pos, normals))
}

fn read_csv(path: &Path, dim: usize, field: &str) -> Result<Points, SceneError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| SceneError::invalid(field, "unreadable", format!("a UTF-8 CSV file ({e})")))?;
    let mut out = Vec::new();
    let mut normals = Vec::new();
    // The columns of the position and of the normal (from a header that names them).
    let mut pos_at: Vec<usize> = (0..dim).collect();
    let mut normal_at: Option<Vec<usize>> = None;
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cells: Result<Vec<f64>, _> = line.split(',').map(|c| c.trim().parse::<f64>()).collect();
        let columns = pos_at.iter().chain(normal_at.iter().flatten());
        match cells {
            Ok(v)
                if columns
                    .clone()
                    .all(|&c| v.get(c).is_some_and(|x| x.is_finite())) =>
            {
                out.push(pos_at.iter().map(|&c| v[c]).collect());
                if let Some(at) = &normal_at {
                    normals.push(at.iter().map(|&c| v[c]).collect());
                }
            }
            Err(_) if out.is_empty() && i == 0 => {
                let names: Vec<&str> = line.split(',').map(str::trim).collect();
                let find = |axes: &[&str]| -> Option<Vec<usize>> {
                    axes[..dim]
                        .iter()
                        .map(|a| names.iter().position(|n| n == a))
                        .collect()
                };
                if let Some(at) = find(&["x", "y", "z"]) {
                    pos_at = at;
                }
                normal_at = find(&["nx", "ny", "nz"]);
            }
            _ => {
                let wanted = columns.max().map_or(dim, |c| c + 1);
                return Err(SceneError::invalid(
                    format!("{field}, line {}", i + 1),
                    format!("{line:?}"),
                    format!("at least {wanted} finite numbers separated by commas"),
                ));
            }
        }
    }
    Ok((out, normal_at.map(|_| normals)))
}
