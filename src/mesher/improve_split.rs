//! Where a trial of the quality stage puts the nodes around its flip or split, before
//! `try_edge` weighs the result (and undoes it unless the worst q of what changed rose).
//!
//! The one-ring placement mends most bad triangles, but not the right isosceles triangle at a
//! right-angle corner (q 0.828): a split of its hypotenuse leaves the new node m with four
//! triangles, whose angles at m sum to 360 degrees, so one of them keeps an angle of 90 or
//! more and q stays at most 0.828 however the nodes move. Each node's move raises only the
//! worst q of its own star, so no single move leaves that balance. The fan placement first puts
//! m where the two triangles at the corner are best (45-67.5-67.5, q 0.945), which makes its
//! other triangles thin; Lawson's flips then give m the neighbours of its new place (five
//! instead of four), and two sweeps of moves over the ring around m, then m, repair the thin
//! ones. On the unit square at h = 0.02 this mended the corner where the one-ring split had
//! failed (0.828 -> 0.944 around it).

use super::improve::{Kind, Triangulation};
use crate::geometry::Domain2;

/// Rings of nodes around m that the fan placement moves. On a polygon graded to 10^4 triangles
/// (benches/speed2d.py) two rings took the quality stage's time from 0.035 to 0.039 s for the
/// same worst q on it, the square, the L-shape and two of the families' cases.
const DEPTH: usize = 1;

/// Sweeps over the ring: a second one raised a blob's worst q from 0.834 to 0.848 (benches'
/// blobs-1) for 5 % of the stage's time; three gave the same as two on the square and the
/// L-shape.
const SWEEPS: usize = 2;

/// The smallest angle at the corner opposite the split edge where a fan is tried (80 degrees, as
/// its cosine): on the graded polygon the 41 of 103 fan trials at corners under 70 degrees
/// (splitting a 60-degree corner in two) all failed, and bounds of 70 to 85 degrees kept the
/// same fans there and on four other cases.
const WIDE: f64 = 0.173_648_177_666_930_3;

impl Triangulation {
    /// Places the nodes of a trial (each key, then every node of the keys' stars) for the best
    /// worst q of their stars, with flips around the keys.
    pub(super) fn place_around(&mut self, keys: &[u32], kind: &[Kind], domain: &Domain2) {
        for &v in keys {
            let star = self.star(v);
            self.optimise_node(&star, v as usize, kind[v as usize], domain);
        }
        let mut around: Vec<u32> = Vec::new();
        for &m in keys {
            self.quality_flips(self.edges_of(&self.star(m)));
            for e in self.star(m) {
                for v in self.tri[e as usize] {
                    if !around.contains(&v) {
                        around.push(v);
                    }
                }
            }
        }
        for v in around {
            let star = self.star(v);
            self.optimise_node(&star, v as usize, kind[v as usize], domain);
        }
        for &m in keys {
            self.quality_flips(self.edges_of(&self.star(m)));
        }
    }

    /// After the split of a bad triangle's edge at m: m where the two halves of the triangle
    /// (`halves`) are best, Lawson's flips around it, then sweeps of node moves over the ring
    /// around m with quality flips. Returns false, for `try_edge` to undo it, when m is left with
    /// four triangles: one of them has an angle of 90 degrees or more at m, so q stays at most
    /// 0.828 there (on the graded polygon a third of the fan trials, none of them kept).
    pub(super) fn place_fan(
        &mut self,
        m: u32,
        halves: [u32; 2],
        kind: &[Kind],
        domain: &Domain2,
    ) -> bool {
        let star = self.star(m);
        self.optimise_node_for(&star, &halves, m as usize, Kind::Free, domain);
        let tris = self.stars_of(&self.rings(m, 1));
        self.lawson(self.edges_of(&tris));
        if self.star(m).len() <= 4 {
            return false;
        }
        for _ in 0..SWEEPS {
            let nodes = self.rings(m, DEPTH);
            for &v in &nodes[1..] {
                let star = self.star(v);
                self.optimise_node(&star, v as usize, kind[v as usize], domain);
            }
            let star = self.star(m);
            self.optimise_node(&star, m as usize, Kind::Free, domain);
            let tris = self.stars_of(&nodes);
            self.quality_flips(self.edges_of(&tris));
        }
        true
    }

    /// Whether the corner k of triangle `c` is wide enough for a fan: splitting a narrow one
    /// only makes two narrower triangles.
    pub(super) fn wide_apex(&self, c: [u32; 3], k: usize) -> bool {
        let [a, b, d] = [c[k], c[(k + 1) % 3], c[(k + 2) % 3]].map(|v| self.pos[v as usize]);
        let (u, w) = ([b[0] - a[0], b[1] - a[1]], [d[0] - a[0], d[1] - a[1]]);
        let dot = u[0] * w[0] + u[1] * w[1];
        dot <= WIDE * ((u[0] * u[0] + u[1] * u[1]) * (w[0] * w[0] + w[1] * w[1])).sqrt()
    }

    /// m and the nodes within `depth` edges of it, nearer rings first (the same order on every
    /// run).
    fn rings(&self, m: u32, depth: usize) -> Vec<u32> {
        let mut out = vec![m];
        let mut from = 0;
        for _ in 0..depth {
            let to = out.len();
            for i in from..to {
                for e in self.star(out[i]) {
                    for v in self.tri[e as usize] {
                        if !out.contains(&v) {
                            out.push(v);
                        }
                    }
                }
            }
            from = to;
        }
        out
    }

    /// The triangles around any of `nodes`, sorted, each once.
    fn stars_of(&self, nodes: &[u32]) -> Vec<u32> {
        let mut tris: Vec<u32> = nodes.iter().flat_map(|&v| self.star(v)).collect();
        tris.sort_unstable();
        tris.dedup();
        tris
    }
}
