//! bubblemesh's own 3D Delaunay kernel: an exact, deterministic Bowyer-Watson tetrahedralization
//! (HXT/geogram layout, symbolic perturbation for degenerate input), boundary recovery by
//! Steiner points for a closed triangulated surface, and sliver removal by local flips.
//!
//! Conventions, fixed here for the whole module: a tet `[a, b, c, d]` is positive when
//! det[b-a, c-a, d-a] > 0 (right-hand rule; see [`predicates::orient`]); output tets are all
//! positive. Points are never moved; exact duplicates are merged into their first occurrence and
//! reported in [`Tetrahedralization::duplicates`].
//!
//! Layout: [`tet_store`] (topology only), [`predicates`] (the only caller of `robust`),
//! [`sort`] (BRIO/Hilbert order), [`insert`] (the kernel, [`Delaunay3`]) with its parts
//! `access` (what an inserter may read and write), `walk` (point location), `cavity` (one
//! Bowyer-Watson insertion) and `check` (the self-checks), `parallel` (the rounds inserted by
//! regions in parallel), [`recover`] (conforming boundary and the sliver flips), [`sliver`]
//! (dihedral angles and counts), [`perturb`] and [`smooth`] (vertex moves for the smallest
//! dihedral angle and for q).
//!
//! References: Bowyer (1981) and Watson (1981) for the insertion; Marot, Pellerin and Remacle,
//! "One machine, one minute, three billion tetrahedra" (2019, HXT) and Lévy's geogram for the
//! data layout; Amenta, Choi and Rote (2003) for BRIO; Shewchuk (1997) for the adaptive exact
//! predicates; Devillers and Teillaud (2011) for the symbolic perturbation; Edelsbrunner (1989)
//! for the termination of the visibility walk in a Delaunay tetrahedralization.
//!
//! Limits: at most 2^31 - 3 points (vertex slots keep a flag bit) and 2^30 tet slots (the
//! `4 * tet + face` encoding in a `u32`), about 150 million points. The large BRIO rounds are inserted in parallel by regions
//! along the Hilbert curve, with the same result on any number of threads.

mod access;
mod cavity;
mod check;
pub mod insert;
mod parallel;
pub mod perturb;
pub mod predicates;
pub mod recover;
pub mod sliver;
pub mod smooth;
pub mod sort;
pub mod tet_store;
mod walk;

pub use insert::{Delaunay3, Inserted};
pub use recover::{conforming_tetrahedralization, Conforming, ConformingOptions};
pub use sliver::{dihedral_angles, min_dihedral, sliver_counts, SliverCounts};

use predicates::{collinear, orient};

/// Why a tetrahedralization could not be built.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum D3Error {
    /// Fewer than four points.
    #[error("need at least 4 points, got {0}")]
    TooFewPoints(usize),
    /// More points than `u32` indices allow.
    #[error("too many points ({0}); at most 2147483645")]
    TooManyPoints(usize),
    /// A coordinate is NaN or infinite.
    #[error("point {index} has a non-finite coordinate")]
    NonFinite {
        /// Index of the point.
        index: usize,
    },
    /// All points lie in one plane (or on one line, or coincide): there is no tet.
    #[error("all points are coplanar: no tetrahedron can be formed")]
    AllCoplanar,
    /// A surface triangle names a point that does not exist.
    #[error("surface triangle {triangle} refers to point {vertex}, but there are {points} points")]
    BadSurfaceIndex {
        /// The triangle.
        triangle: usize,
        /// The vertex index it names.
        vertex: u32,
        /// Number of points.
        points: usize,
    },
    /// A surface triangle has a repeated vertex (possibly after merging duplicate points).
    #[error("surface triangle {0} is degenerate (two of its vertices coincide)")]
    DegenerateTriangle(usize),
    /// Markers and triangles differ in number.
    #[error("{markers} markers for {triangles} surface triangles")]
    MarkerCount {
        /// Number of markers given.
        markers: usize,
        /// Number of triangles.
        triangles: usize,
    },
    /// The surface has an edge used by an odd number of triangles.
    #[error("surface is not closed: edge ({a}, {b}) belongs to {count} triangle(s)")]
    OpenSurface {
        /// First vertex of the edge.
        a: u32,
        /// Second vertex.
        b: u32,
        /// Number of triangles using it.
        count: usize,
    },
}

/// The kernel's error as the user sees it: bad input (exit code 2), printed as before, with the
/// typed error kept as its source.
impl From<D3Error> for crate::Error {
    fn from(source: D3Error) -> Self {
        crate::Error::Delaunay3(source)
    }
}

/// A Delaunay tetrahedralization of a point set over its convex hull.
#[derive(Clone, Debug, PartialEq)]
pub struct Tetrahedralization {
    /// The input points, unchanged (duplicates included, but unused by any tet).
    pub points: Vec<[f64; 3]>,
    /// The finite tets, positively oriented, as indices into `points`.
    pub tets: Vec<[u32; 4]>,
    /// `[duplicate, kept]` for each input point equal to an earlier-kept one, in input order of
    /// insertion; the duplicate is merged into `kept` and appears in no tet.
    pub duplicates: Vec<[u32; 2]>,
}

/// The seed of the BRIO shuffle: fixed, so the same input gives the same output bytes.
const BRIO_SEED: u64 = 0x0B0B_B1E5;

/// A kernel built over `points` with everything inserted, plus the map from its internal
/// (insertion-ordered) vertex indices back to input indices.
pub struct Built {
    /// The kernel; its points are the input points in insertion order.
    pub kernel: Delaunay3,
    /// `input[i]` is the input index of internal vertex `i` (of a kept vertex, the first input
    /// index among its copies).
    pub input: Vec<u32>,
    /// `[duplicate, kept]` pairs, as input indices.
    pub duplicates: Vec<[u32; 2]>,
    /// `kept[i]`: the internal vertex that input point `i` became (itself, or the vertex it
    /// duplicates).
    pub vertex_of_input: Vec<u32>,
}

/// Validate `points` and build the kernel in BRIO order.
///
/// # Runtime
/// Expected O(n log n); about a second per million random points on one core.
pub fn build(points: &[[f64; 3]]) -> Result<Built, D3Error> {
    let n = points.len();
    if n < 4 {
        return Err(D3Error::TooFewPoints(n));
    }
    if n > (tet_store::INF - 2) as usize {
        return Err(D3Error::TooManyPoints(n));
    }
    if let Some(index) = points.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
        return Err(D3Error::NonFinite { index });
    }
    // BRIO rather than one Hilbert sweep: measured 15-20 % faster on 10^6 random points, and
    // it keeps the expected-case guarantees of randomized insertion.
    let brio = sort::brio_rounds(points, BRIO_SEED);
    let order = brio.order;
    let pts: Vec<[f64; 3]> = order.iter().map(|&i| points[i as usize]).collect();
    let first = first_tet(&pts).ok_or(D3Error::AllCoplanar)?;
    let mut kernel = Delaunay3::new(pts, first);
    let mut merged = Vec::new();
    for w in brio.ends.windows(2) {
        if w[1] - w[0] >= parallel::MIN_ROUND {
            parallel::insert_round(&mut kernel, w[0]..w[1], &brio.keys, &first, &mut merged);
            continue;
        }
        for i in w[0] as u32..w[1] as u32 {
            if first.contains(&i) {
                continue;
            }
            if let Inserted::Duplicate(v) = kernel.insert(i) {
                merged.push((i, v));
            }
        }
    }
    // A point that BRIO inserts before an earlier copy of it is the one kept: name every kept
    // vertex by the first input index of its copies, as the contract says.
    let mut input = order.clone();
    for &(i, v) in &merged {
        input[v as usize] = input[v as usize].min(order[i as usize]);
    }
    let mut duplicates: Vec<[u32; 2]> = Vec::with_capacity(merged.len());
    for &(i, v) in &merged {
        let first = input[v as usize];
        for copy in [order[i as usize], order[v as usize]] {
            if copy != first {
                duplicates.push([copy, first]);
            }
        }
    }
    duplicates.sort_unstable();
    duplicates.dedup();
    // One scatter pass after the insertions, not a random write per insertion in between.
    let mut vertex_of_input = vec![u32::MAX; n];
    for (i, &o) in order.iter().enumerate() {
        vertex_of_input[o as usize] = i as u32;
    }
    for (i, v) in merged {
        vertex_of_input[order[i as usize] as usize] = v;
    }
    Ok(Built {
        kernel,
        input,
        duplicates,
        vertex_of_input,
    })
}

/// The first four affinely independent points, in order: the seed tet.
fn first_tet(p: &[[f64; 3]]) -> Option<[u32; 4]> {
    let i1 = (1..p.len()).find(|&i| p[i] != p[0])?;
    let i2 = (i1 + 1..p.len()).find(|&i| !collinear(&p[0], &p[i1], &p[i]))?;
    let i3 = (i2 + 1..p.len()).find(|&i| orient(&p[0], &p[i1], &p[i2], &p[i]) != 0)?;
    Some([0, i1 as u32, i2 as u32, i3 as u32])
}

/// The Delaunay tetrahedralization of `points` over their convex hull, like `tetgen` on a
/// `.node` file. Exact for any input (grids, cospherical points): ties are broken by symbolic
/// perturbation. Duplicate points are merged and reported, not an error.
///
/// ```
/// use bubblemesh::delaunay::d3::tetrahedralize;
/// let cube: Vec<[f64; 3]> = (0..8)
///     .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
///     .collect();
/// let t = tetrahedralize(&cube).unwrap();
/// assert!(t.tets.len() == 5 || t.tets.len() == 6);
/// ```
///
/// # Runtime
/// Expected O(n log n): the spatial sort, then O(1) expected work per point.
pub fn tetrahedralize(points: &[[f64; 3]]) -> Result<Tetrahedralization, D3Error> {
    let b = build(points)?;
    let tets = b.kernel.finite_tets_with(|v| b.input[v as usize]);
    Ok(Tetrahedralization {
        points: points.to_vec(),
        tets,
        duplicates: b.duplicates,
    })
}
