//! A 3D domain bounded by planar facets (polygons with holes, one marker each), the input of the
//! 3D mesher: its feature edges (where two facets meet) carry the curve bubbles, its facets are
//! packed one by one in their own plane, and its inside test keeps interior bubbles in.

use super::facet3::{check_facet, cross, dot, newell, norm, sub, Checked};
use super::surface3::{
    check_distinct, check_manifold_vertices, check_one_shell, feature_edges, first_intersection,
    orientation_flips,
};
use super::tribvh::{box_of, BoxTree};
use crate::{Error, Result};

/// A planar facet: loop 0 is its outline, the others are holes; every loop runs
/// counter-clockwise seen from outside the domain (its right-hand normal points out), holes
/// the other way round.
#[derive(Clone, Debug, PartialEq)]
pub struct Facet3 {
    /// Vertex indices of each loop into `Domain3::vertices`.
    pub loops: Vec<Vec<u32>>,
    /// The marker carried to the mesh's boundary triangles.
    pub marker: i32,
    /// Unit outward normal.
    pub normal: [f64; 3],
}

/// An edge where two facets meet: a feature curve of the paper's section 2.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FeatureEdge {
    /// End vertices, the smaller index first.
    pub ends: [u32; 2],
    /// The two facets that share it, the smaller index first.
    pub facets: [u32; 2],
}

/// An orthonormal frame in the plane of a facet: `p = origin + x u + y v`, with `u × v` the
/// outward normal, so the facet's outline is counter-clockwise in (x, y).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneFrame {
    /// A point of the plane (the outline's first vertex).
    pub origin: [f64; 3],
    /// First in-plane axis.
    pub u: [f64; 3],
    /// Second in-plane axis.
    pub v: [f64; 3],
    /// Outward normal.
    pub normal: [f64; 3],
}

impl PlaneFrame {
    /// In-plane coordinates of `p` (projected onto the plane).
    pub fn to_plane(&self, p: [f64; 3]) -> [f64; 2] {
        let d = sub(p, self.origin);
        [dot(d, self.u), dot(d, self.v)]
    }

    /// The 3D point of in-plane coordinates `q`.
    pub fn to_space(&self, q: [f64; 2]) -> [f64; 3] {
        let mut p = self.origin;
        for k in 0..3 {
            p[k] += q[0] * self.u[k] + q[1] * self.v[k];
        }
        p
    }
}

/// A closed polyhedral domain: its vertices, its planar facets and their feature edges.
#[derive(Clone, Debug, PartialEq)]
pub struct Domain3 {
    /// Vertex coordinates: every one a corner of some facet.
    pub vertices: Vec<[f64; 3]>,
    /// The facets, outward.
    pub facets: Vec<Facet3>,
    /// Every facet edge once, sorted by its ends.
    pub edges: Vec<FeatureEdge>,
    /// The facets' triangles (outward, over the facets' own vertices), facet after facet.
    pub(super) triangles: Vec<[u32; 3]>,
    /// Where each facet's triangles start in `triangles` (and, last, their count).
    pub(super) tri_start: Vec<u32>,
    /// A box tree of the triangles, for the inside test and the boundary distance.
    pub(super) tree: BoxTree,
}

/// The largest distance of a facet's vertex from its plane, relative to the domain's size
/// (the diagonal of its box, or its largest coordinate when that is larger). STL stores f32:
/// a CAD kernel's slanted faces are off their planes by up to 6e-8 of the coordinates there
/// (measured on a rotated holed block written by Gmsh: 1.2e-8), so 1e-6 accepts every such
/// file while a quad bent by 1e-4 of the part is refused.
pub const PLANARITY_TOLERANCE: f64 = 1e-6;

impl Domain3 {
    /// A domain from its vertices and its facets (loops of vertex indices, outline first, and
    /// a marker). The facets may come in either orientation as long as they agree (holes are
    /// turned against their outline); an inside-out surface is turned outward. Validated:
    /// each facet (at least 3 distinct vertices per loop, non-zero area, planar within
    /// [`PLANARITY_TOLERANCE`], a simple polygon with its holes inside), then the surface
    /// (closed, manifold, oriented consistently, no two vertices at one point, no facets that
    /// intersect, one shell). Vertices no facet uses are dropped (the others keep their order).
    pub fn from_facets(vertices: Vec<[f64; 3]>, facets: Vec<(Vec<Vec<u32>>, i32)>) -> Result<Self> {
        Self::build(vertices, facets, false)
    }

    /// [`Domain3::from_facets`] for facets without an orientation of their own (TetGen's
    /// polygons): facets are turned to agree with the first across shared edges.
    pub fn from_unoriented_facets(
        vertices: Vec<[f64; 3]>,
        facets: Vec<(Vec<Vec<u32>>, i32)>,
    ) -> Result<Self> {
        Self::build(vertices, facets, true)
    }

    fn build(
        vertices: Vec<[f64; 3]>,
        facets: Vec<(Vec<Vec<u32>>, i32)>,
        orient: bool,
    ) -> Result<Self> {
        if let Some((i, x, why)) = super::first_coordinate_problem(&vertices) {
            return Err(Error::input(match x.is_finite() {
                false => format!("vertex {i} is not finite"),
                true => format!("vertex {i}: coordinate {x:e} {why}"),
            }));
        }
        let (lo, hi) = bbox3(&vertices);
        let scale = (0..3)
            .map(|k| lo[k].abs().max(hi[k].abs()))
            .fold(norm(sub(hi, lo)), f64::max);
        let tol = PLANARITY_TOLERANCE * scale;
        let mut checked = Vec::with_capacity(facets.len());
        let mut markers = Vec::with_capacity(facets.len());
        for (f, (loops, marker)) in facets.into_iter().enumerate() {
            checked.push(check_facet(&vertices, f, loops, tol)?);
            markers.push(marker);
        }
        if checked.is_empty() {
            return Err(Error::input("the surface has no facets"));
        }
        if orient {
            let loops: Vec<Vec<Vec<u32>>> = checked.iter().map(|c| c.loops.clone()).collect();
            for (c, flip) in checked.iter_mut().zip(orientation_flips(&loops)) {
                if flip {
                    turn(c);
                }
            }
        }
        let loops: Vec<Vec<Vec<u32>>> = checked.iter().map(|c| c.loops.clone()).collect();
        let edges = feature_edges(&loops)?;
        let mut used: Vec<u32> = loops.iter().flatten().flatten().copied().collect();
        used.sort_unstable();
        used.dedup();
        check_distinct(&vertices, &used)?;
        check_manifold_vertices(&vertices, &loops)?;
        let mut triangles = Vec::new();
        let mut tri_start = vec![0u32];
        let mut facet_of = Vec::new();
        for (f, c) in checked.iter().enumerate() {
            triangles.extend_from_slice(&c.triangles);
            facet_of.extend(std::iter::repeat_n(f as u32, c.triangles.len()));
            tri_start.push(triangles.len() as u32);
        }
        if let Some((f, g, p)) = first_intersection(&vertices, &triangles, &facet_of) {
            return Err(Error::input(format!(
                "facets {f} and {g} intersect (near ({:.6}, {:.6}, {:.6}))",
                p[0], p[1], p[2]
            )));
        }
        check_one_shell(checked.len(), &edges)?;
        // the used vertices keep their order, so renumbering keeps every edge's ends sorted
        let mut new = vec![u32::MAX; vertices.len()];
        for (k, &v) in used.iter().enumerate() {
            new[v as usize] = k as u32;
        }
        let re = |v: &mut u32| *v = new[*v as usize];
        let mut d = Domain3 {
            vertices: used.iter().map(|&v| vertices[v as usize]).collect(),
            facets: checked
                .into_iter()
                .zip(markers)
                .map(|(mut c, marker)| {
                    c.loops.iter_mut().flatten().for_each(re);
                    Facet3 {
                        loops: c.loops,
                        marker,
                        normal: c.normal,
                    }
                })
                .collect(),
            edges,
            triangles,
            tri_start,
            tree: BoxTree::default(),
        };
        d.edges
            .iter_mut()
            .for_each(|e| e.ends.iter_mut().for_each(re));
        d.triangles.iter_mut().flatten().for_each(re);
        if d.signed_volume() < 0.0 {
            for f in &mut d.facets {
                for l in &mut f.loops {
                    l.reverse();
                }
                f.normal = f.normal.map(|x| -x);
            }
            for t in &mut d.triangles {
                t.swap(1, 2);
            }
        }
        d.tree = BoxTree::new(
            d.triangles
                .iter()
                .map(|t| box_of(&t.map(|v| d.vertices[v as usize])))
                .collect(),
        );
        Ok(d)
    }

    /// The box `[min, max]` with the face markers 1 x = min, 2 x = max, 3 y = min, 4 y = max,
    /// 5 z = min, 6 z = max.
    pub fn cuboid(min: [f64; 3], max: [f64; 3]) -> Result<Self> {
        if (0..3).any(|k| !(max[k] > min[k]) || !min[k].is_finite() || !max[k].is_finite()) {
            return Err(Error::input(format!(
                "geometry.box: max {max:?} must exceed min {min:?} in every coordinate"
            )));
        }
        let v: Vec<[f64; 3]> = (0..8)
            .map(|i| {
                [
                    if i & 1 == 0 { min[0] } else { max[0] },
                    if i & 2 == 0 { min[1] } else { max[1] },
                    if i & 4 == 0 { min[2] } else { max[2] },
                ]
            })
            .collect();
        let faces = [
            (vec![0, 4, 6, 2], 1),
            (vec![1, 3, 7, 5], 2),
            (vec![0, 1, 5, 4], 3),
            (vec![2, 6, 7, 3], 4),
            (vec![0, 2, 3, 1], 5),
            (vec![4, 5, 7, 6], 6),
        ];
        Self::from_facets(v, faces.into_iter().map(|(l, m)| (vec![l], m)).collect())
    }

    /// The prism of a polygon with holes swept in z from 0 to `height`. The polygon is checked
    /// as a 2D domain (its errors name `geometry.extrude.outer` and `.holes[k]`). Facets, in
    /// this order: the side face of each outer edge i (vertex i to i + 1), marker `markers[i]`
    /// (default i + 1); the side faces of each hole's edges, `hole_markers[k][i]` (default 0);
    /// the bottom (z = 0), `bottom_marker` (default n + 1, n the outer edges); the top
    /// (z = height), `top_marker` (default n + 2). Vertex i of the loops (concatenated) is at
    /// z = 0, vertex i + m (m vertices in all) above it at z = height.
    #[allow(clippy::too_many_arguments)]
    pub fn extrude(
        outer: Vec<[f64; 2]>,
        markers: Option<Vec<i32>>,
        holes: Vec<Vec<[f64; 2]>>,
        hole_markers: Option<Vec<Vec<i32>>>,
        height: f64,
        bottom_marker: Option<i32>,
        top_marker: Option<i32>,
    ) -> Result<Self> {
        super::extrude::extrude(
            outer,
            markers,
            holes,
            hole_markers,
            height,
            bottom_marker,
            top_marker,
        )
    }

    /// A triangulation of facet `f` over its own vertices (no new point), outward.
    pub fn facet_triangles(&self, f: usize) -> Vec<[u32; 3]> {
        self.triangles[self.tri_start[f] as usize..self.tri_start[f + 1] as usize].to_vec()
    }

    /// The area of facet `f`.
    pub fn facet_area(&self, f: usize) -> f64 {
        let n = self.facets[f].normal;
        self.facets[f]
            .loops
            .iter()
            .map(|l| dot(newell(&self.vertices, l), n))
            .sum()
    }

    /// The in-plane frame of facet `f`.
    pub fn facet_frame(&self, f: usize) -> PlaneFrame {
        let facet = &self.facets[f];
        let l = &facet.loops[0];
        let origin = self.vertices[l[0] as usize];
        let n = facet.normal;
        // the outline's longest edge from its first vertex direction gives u
        let mut u = [0.0; 3];
        for w in l.windows(2) {
            let e = sub(self.vertices[w[1] as usize], self.vertices[w[0] as usize]);
            let e = sub(e, scale(n, dot(e, n)));
            if norm(e) > norm(u) {
                u = e;
            }
        }
        let u = scale(u, 1.0 / norm(u));
        let v = cross(n, u);
        PlaneFrame {
            origin,
            u,
            v,
            normal: n,
        }
    }

    /// The enclosed volume (positive once the facets face outward).
    pub fn volume(&self) -> f64 {
        self.signed_volume()
    }

    fn signed_volume(&self) -> f64 {
        // divergence theorem: V = 1/3 Σ (x · n) A over the facets, each loop's vector area
        // (Newell's) signed by its orientation
        let mut vol = 0.0;
        for f in &self.facets {
            for l in &f.loops {
                let a = newell(&self.vertices, l);
                let x = self.vertices[l[0] as usize];
                vol += dot(x, a) / 3.0;
            }
        }
        vol
    }

    /// Axis-aligned bounding box of the vertices.
    pub fn bounding_box(&self) -> ([f64; 3], [f64; 3]) {
        bbox3(&self.vertices)
    }
}

/// The box of points.
pub(super) fn bbox3(v: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in v {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

/// Turns a checked facet: its loops, normal and triangles.
fn turn(c: &mut Checked) {
    for l in &mut c.loops {
        l.reverse();
    }
    c.normal = c.normal.map(|x| -x);
    for t in &mut c.triangles {
        t.swap(1, 2);
    }
}

fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    a.map(|x| x * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cuboid_volume_inside_and_distance() {
        let d = Domain3::cuboid([0.0, 0.0, 0.0], [2.0, 1.0, 1.0]).unwrap();
        assert!((d.volume() - 2.0).abs() < 1e-12);
        assert_eq!(d.edges.len(), 12);
        assert!(d.contains([1.0, 0.5, 0.5]));
        assert!(!d.contains([2.5, 0.5, 0.5]));
        assert!((d.boundary_distance([1.0, 0.5, 0.4], 10.0) - 0.4).abs() < 1e-12);
        assert!((d.boundary_distance([3.0, 2.0, 0.5], 10.0) - 2f64.sqrt()).abs() < 1e-12);
        for f in 0..6 {
            let fr = d.facet_frame(f);
            let c = cross(fr.u, fr.v);
            assert!(norm(sub(c, fr.normal)) < 1e-12);
            let p = d.vertices[d.facets[f].loops[0][2] as usize];
            assert!(norm(sub(fr.to_space(fr.to_plane(p)), p)) < 1e-12);
        }
        // outward: the x = max face's normal is +x
        assert!((d.facets[1].normal[0] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn inside_out_is_turned_and_open_surface_named() {
        let d = Domain3::cuboid([0.0; 3], [1.0; 3]).unwrap();
        let flipped: Vec<_> = d
            .facets
            .iter()
            .map(|f| {
                let mut l = f.loops[0].clone();
                l.reverse();
                (vec![l], f.marker)
            })
            .collect();
        let e = Domain3::from_facets(d.vertices.clone(), flipped).unwrap();
        assert!((e.volume() - 1.0).abs() < 1e-12);
        assert_eq!(e.facets[1].normal, d.facets[1].normal);
        let open: Vec<_> = d.facets[..5]
            .iter()
            .map(|f| (f.loops.clone(), f.marker))
            .collect();
        let err = Domain3::from_facets(d.vertices.clone(), open).unwrap_err();
        assert!(err.to_string().contains("open"), "{err}");
    }
}
