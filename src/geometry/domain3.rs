//! A 3D domain bounded by planar facets (polygons with holes, one marker each), the input of the
//! 3D mesher: its feature edges (where two facets meet) carry the curve bubbles, its facets are
//! packed one by one in their own plane, and its inside test keeps interior bubbles in.

use super::polygon::point_in_loop;
use crate::{Error, Result};
use std::collections::BTreeMap;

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
    /// Vertex coordinates.
    pub vertices: Vec<[f64; 3]>,
    /// The facets, outward.
    pub facets: Vec<Facet3>,
    /// Every facet edge once, sorted by its ends.
    pub edges: Vec<FeatureEdge>,
}

impl Domain3 {
    /// A domain from its vertices and its facets (loops of vertex indices and a marker). The
    /// facets may come in either orientation as long as they agree; an inside-out surface is
    /// turned outward. Every edge must be shared by exactly two facets.
    pub fn from_facets(vertices: Vec<[f64; 3]>, facets: Vec<(Vec<Vec<u32>>, i32)>) -> Result<Self> {
        if let Some((i, _)) = vertices
            .iter()
            .enumerate()
            .find(|(_, p)| p.iter().any(|x| !x.is_finite()))
        {
            return Err(Error::input(format!("vertex {i} is not finite")));
        }
        let mut out = Vec::with_capacity(facets.len());
        for (f, (loops, marker)) in facets.into_iter().enumerate() {
            if loops.is_empty() || loops.iter().any(|l| l.len() < 3) {
                return Err(Error::input(format!(
                    "facet {f}: a loop with fewer than 3 vertices"
                )));
            }
            if let Some(&v) = loops
                .iter()
                .flatten()
                .find(|&&v| v as usize >= vertices.len())
            {
                return Err(Error::input(format!(
                    "facet {f}: vertex {v} does not exist"
                )));
            }
            let n = newell(&vertices, &loops[0]);
            let len = norm(n);
            if !(len > 0.0) {
                return Err(Error::input(format!("facet {f}: degenerate (zero area)")));
            }
            out.push(Facet3 {
                loops,
                marker,
                normal: n.map(|x| x / len),
            });
        }
        let mut d = Domain3 {
            vertices,
            facets: out,
            edges: Vec::new(),
        };
        d.edges = feature_edges(&d.facets)?;
        if d.signed_volume() < 0.0 {
            for f in &mut d.facets {
                for l in &mut f.loops {
                    l.reverse();
                }
                f.normal = f.normal.map(|x| -x);
            }
        }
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
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &self.vertices {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    }

    /// True when `p` lies inside the domain (even-odd count of the facets a fixed ray from
    /// `p` crosses; its direction is irrational, so it meets no edge of an axis-aligned part).
    pub fn contains(&self, p: [f64; 3]) -> bool {
        const DIR: [f64; 3] = [0.577_215_664_901_532_9, 0.318_309_1, 0.751_872_4];
        let mut inside = false;
        for f in 0..self.facets.len() {
            let fr = self.facet_frame(f);
            let dn = dot(DIR, fr.normal);
            if dn == 0.0 {
                continue;
            }
            let t = dot(sub(fr.origin, p), fr.normal) / dn;
            if t <= 0.0 {
                continue;
            }
            let hit = [p[0] + t * DIR[0], p[1] + t * DIR[1], p[2] + t * DIR[2]];
            if self.in_facet(f, &fr, hit) {
                inside = !inside;
            }
        }
        inside
    }

    /// True when the point `x` of facet `f`'s plane lies inside the facet polygon.
    fn in_facet(&self, f: usize, fr: &PlaneFrame, x: [f64; 3]) -> bool {
        let q = fr.to_plane(x);
        let mut inside = false;
        for l in &self.facets[f].loops {
            let lp: Vec<[f64; 2]> = l
                .iter()
                .map(|&v| fr.to_plane(self.vertices[v as usize]))
                .collect();
            if point_in_loop(q, &lp) {
                inside = !inside;
            }
        }
        inside
    }

    /// Distance from `p` to the boundary surface, or `limit` when it is farther than that.
    pub fn boundary_distance(&self, p: [f64; 3], limit: f64) -> f64 {
        let mut best = limit;
        for f in 0..self.facets.len() {
            let fr = self.facet_frame(f);
            let d = dot(sub(p, fr.origin), fr.normal);
            if d.abs() >= best {
                continue;
            }
            let foot = sub(p, scale(fr.normal, d));
            if self.in_facet(f, &fr, foot) {
                best = d.abs();
                continue;
            }
            for l in &self.facets[f].loops {
                for i in 0..l.len() {
                    let a = self.vertices[l[i] as usize];
                    let b = self.vertices[l[(i + 1) % l.len()] as usize];
                    best = best.min(segment_distance(p, a, b));
                }
            }
        }
        best
    }
}

/// Every facet edge with the two facets that share it; an edge of one facet (an open surface)
/// or of more than two (non-manifold) is an error naming it.
fn feature_edges(facets: &[Facet3]) -> Result<Vec<FeatureEdge>> {
    let mut by_edge: BTreeMap<[u32; 2], Vec<u32>> = BTreeMap::new();
    for (f, facet) in facets.iter().enumerate() {
        for l in &facet.loops {
            for i in 0..l.len() {
                let (a, b) = (l[i], l[(i + 1) % l.len()]);
                if a == b {
                    return Err(Error::input(format!(
                        "facet {f}: vertex {a} repeated in a loop"
                    )));
                }
                by_edge
                    .entry([a.min(b), a.max(b)])
                    .or_default()
                    .push(f as u32);
            }
        }
    }
    by_edge
        .into_iter()
        .map(|(ends, fs)| match fs.as_slice() {
            [f, g] if f != g => Ok(FeatureEdge {
                ends,
                facets: [*f.min(g), *f.max(g)],
            }),
            [f] => Err(Error::input(format!(
                "facet {f}: edge {}-{} belongs to no other facet (the surface is open)",
                ends[0], ends[1]
            ))),
            _ => Err(Error::input(format!(
                "edge {}-{} is shared by {} facets (non-manifold)",
                ends[0],
                ends[1],
                fs.len()
            ))),
        })
        .collect()
}

/// Newell's vector area of a loop: its direction is the right-hand normal, its length the area.
fn newell(v: &[[f64; 3]], l: &[u32]) -> [f64; 3] {
    let mut n = [0.0; 3];
    let o = v[l[0] as usize];
    for i in 1..l.len().saturating_sub(1) {
        let a = sub(v[l[i] as usize], o);
        let b = sub(v[l[i + 1] as usize], o);
        let c = cross(a, b);
        for k in 0..3 {
            n[k] += 0.5 * c[k];
        }
    }
    n
}

fn segment_distance(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let ab = sub(b, a);
    let l2 = dot(ab, ab);
    let t = if l2 > 0.0 {
        (dot(sub(p, a), ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    norm(sub(
        p,
        [a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]],
    ))
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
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
