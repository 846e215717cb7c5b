//! Nearest-point queries on a 3D domain's boundary for the size fields: the closest boundary
//! point (where a sample outside the domain takes its size from), and the distance to the
//! facets other than a given few (a facet's local feature size skips the facet and those
//! touching it), both through the facets' triangle box tree in about log F nodes.

use super::domain3::Domain3;
use super::facet3::{cross, dot, norm, sub};
use super::query3::closest_on_triangle;
use std::cell::Cell;

impl Domain3 {
    /// The facet of triangle `t` (triangles are stored facet after facet).
    fn facet_of_triangle(&self, t: u32) -> usize {
        self.tri_start.partition_point(|&s| s <= t) - 1
    }

    /// The point of the boundary surface nearest to `p`, and its facet.
    pub fn closest_boundary_point(&self, p: [f64; 3]) -> ([f64; 3], usize) {
        let best = Cell::new((f64::INFINITY, p, 0u32));
        self.tree.nearest(p, f64::INFINITY, |t| {
            let [a, b, c] = self.triangles[t as usize].map(|v| self.vertices[v as usize]);
            let q = closest_on_triangle(p, a, b, c);
            let d = norm(sub(p, q));
            let (bd, _, bt) = best.get();
            // ties to the lower triangle, whatever order the tree opens them in
            if d < bd || (d == bd && t < bt) {
                best.set((d, q, t));
            }
            d
        });
        let (_, q, t) = best.get();
        (q, self.facet_of_triangle(t))
    }

    /// Distance from `p` to the boundary without the facets in `skip` (sorted), or `limit`
    /// when that is farther.
    pub fn boundary_distance_except(&self, p: [f64; 3], limit: f64, skip: &[u32]) -> f64 {
        self.tree.nearest(p, limit, |t| {
            if skip
                .binary_search(&(self.facet_of_triangle(t) as u32))
                .is_ok()
            {
                return f64::INFINITY;
            }
            let [a, b, c] = self.triangles[t as usize].map(|v| self.vertices[v as usize]);
            norm(sub(p, closest_on_triangle(p, a, b, c)))
        })
    }

    /// The dihedral angle (degrees) inside the domain at feature edge `e`: 90 at a box's edge,
    /// over 180 at a re-entrant edge (350 in a 10-degree notch), near 0 at a thin wedge's edge.
    pub fn edge_dihedral(&self, e: usize) -> f64 {
        let edge = &self.edges[e];
        let [a, b] = edge.ends;
        let [f, g] = edge.facets.map(|f| &self.facets[f as usize]);
        // facet f's loops run counter-clockwise seen from outside, so its inside lies to the
        // left of the edge as f runs it
        let runs_ab = f
            .loops
            .iter()
            .any(|l| (0..l.len()).any(|i| l[i] == a && l[(i + 1) % l.len()] == b));
        let (pa, pb) = (self.vertices[a as usize], self.vertices[b as usize]);
        let t = if runs_ab { sub(pb, pa) } else { sub(pa, pb) };
        let into_f = cross(f.normal, t);
        let cos = dot(f.normal, g.normal).clamp(-1.0, 1.0);
        let turn = cos.acos().to_degrees();
        // convex when g's outward normal points away from f's inside
        if dot(g.normal, into_f) < 0.0 {
            180.0 - turn
        } else {
            180.0 + turn
        }
    }

    /// The sharpest feature edge (dihedral angle farthest from 180) among those within twice
    /// the nearest one's distance of `p`, with its distance: where a failure near `p` comes
    /// from.
    pub fn sharp_edge_near(&self, p: [f64; 3]) -> Option<(usize, f64)> {
        let (_, near) = self.nearest_edge(p)?;
        (0..self.edges.len())
            .map(|e| (e, self.edge_distance(e, p)))
            .filter(|&(_, d)| d <= 2.0 * near)
            .max_by(|x, y| {
                let s = |e: usize| (self.edge_dihedral(e) - 180.0).abs();
                s(x.0).total_cmp(&s(y.0)).then(y.0.cmp(&x.0))
            })
    }

    /// The distance from `p` to feature edge `e`.
    pub fn edge_distance(&self, e: usize, p: [f64; 3]) -> f64 {
        let [a, b] = self.edges[e].ends.map(|v| self.vertices[v as usize]);
        let (t, w) = (sub(b, a), sub(p, a));
        let u = (dot(w, t) / dot(t, t)).clamp(0.0, 1.0);
        norm(sub(p, [a[0] + u * t[0], a[1] + u * t[1], a[2] + u * t[2]]))
    }

    /// The feature edge nearest to `p`, with its distance.
    pub fn nearest_edge(&self, p: [f64; 3]) -> Option<(usize, f64)> {
        (0..self.edges.len())
            .map(|e| (e, self.edge_distance(e, p)))
            .min_by(|x, y| x.1.total_cmp(&y.1).then(x.0.cmp(&y.0)))
    }

    /// For each facet, the facets that share a vertex with it, itself included (sorted): the
    /// ones whose nearness to it is the shape of a corner or an edge, not a small feature.
    pub fn touching_facets(&self) -> Vec<Vec<u32>> {
        let mut at_vertex: Vec<Vec<u32>> = vec![Vec::new(); self.vertices.len()];
        for (f, facet) in self.facets.iter().enumerate() {
            for &v in facet.loops.iter().flatten() {
                at_vertex[v as usize].push(f as u32);
            }
        }
        (0..self.facets.len())
            .map(|f| {
                let mut t: Vec<u32> = self.facets[f]
                    .loops
                    .iter()
                    .flatten()
                    .flat_map(|&v| at_vertex[v as usize].iter().copied())
                    .collect();
                t.sort_unstable();
                t.dedup();
                t
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_point_and_distance_skipping_facets() {
        let d = Domain3::cuboid([0.0; 3], [1.0, 1.0, 0.02]).unwrap();
        let (q, f) = d.closest_boundary_point([0.5, 0.5, 0.5]);
        assert_eq!(q, [0.5, 0.5, 0.02]);
        assert!(d.facets[f].normal[2] > 0.5);
        let touch = d.touching_facets();
        // every facet of a box touches all but its opposite one
        assert!(touch.iter().all(|t| t.len() == 5));
        let p = [0.5, 0.5, 0.02];
        assert!(d.boundary_distance(p, 1.0) == 0.0);
        let dist = d.boundary_distance_except(p, 1.0, &touch[f]);
        assert!((dist - 0.02).abs() < 1e-12, "{dist}");
        assert_eq!(d.boundary_distance_except(p, 0.01, &touch[f]), 0.01);
        for e in 0..d.edges.len() {
            assert!((d.edge_dihedral(e) - 90.0).abs() < 1e-9);
        }
        let (e, dist) = d.nearest_edge([0.5, -0.1, 0.0]).unwrap();
        assert!(
            (dist - 0.1).abs() < 1e-12
                && d.edges[e]
                    .ends
                    .iter()
                    .all(|&v| d.vertices[v as usize][1] == 0.0)
        );
    }
}
