//! The queries the 3D packer asks of a domain for every interior bubble, through the box tree
//! of the facets' triangles: the inside test (an exact even-odd ray count that tries another
//! ray when one grazes an edge or a corner) and the distance to the boundary surface.

use super::domain3::Domain3;
use super::facet3::{cross, dot, norm, sub};
use super::predicates::{orient2d, orient3d};

/// Ray directions of the inside test, tried in turn until one meets no edge or corner of the
/// surface: irrational-looking, so that none lies in a plane of an axis-aligned part.
const RAYS: [[f64; 3]; 4] = [
    [0.577_215_664_901_532_9, 0.318_273_412, 0.751_872_438_413_6],
    [-0.414_278_3, 0.693_811_9, 0.271_903_1],
    [0.301_787_2, -0.830_993_219_651_3, -0.467_336_195_781_2],
    [
        -0.707_951_3,
        -0.267_949_192_431_122_7,
        0.654_653_670_707_977,
    ],
];

fn sign(x: f64) -> i8 {
    (x > 0.0) as i8 - (x < 0.0) as i8
}

impl Domain3 {
    /// True when `p` lies inside the domain or on its boundary: the parity of the facet
    /// triangles a ray from `p` crosses, decided by exact orientation tests; a ray through an
    /// edge or a corner is discarded for the next direction.
    pub fn contains(&self, p: [f64; 3]) -> bool {
        // the triangles' box is the vertices' box, kept, where bounding_box scans the vertices
        let [lo, hi] = self.tree.bounds();
        if (0..3).any(|k| p[k] < lo[k] || p[k] > hi[k]) {
            return false;
        }
        let reach = 2.0 * norm(sub(hi, lo)) + 1.0;
        for d in RAYS {
            let q = [
                p[0] + reach * d[0],
                p[1] + reach * d[1],
                p[2] + reach * d[2],
            ];
            if let Some(inside) = self.ray_parity(p, q) {
                return inside;
            }
        }
        // every ray grazed something: p sits on a web of edges; call it inside when it is
        // within rounding of the surface
        self.boundary_distance(p, 1.0) == 0.0
    }

    /// The parity of the triangles the segment p-q crosses (true when `p` is on one), or None
    /// when the segment meets an edge or a corner or runs in a facet's plane.
    fn ray_parity(&self, p: [f64; 3], q: [f64; 3]) -> Option<bool> {
        let mut odd = false;
        let mut degenerate = false;
        let mut on_surface = false;
        self.tree.along_segment(p, q, |t| {
            if degenerate || on_surface {
                return;
            }
            let [a, b, c] = self.triangles[t as usize].map(|v| self.vertices[v as usize]);
            let (sp, sq) = (sign(orient3d(a, b, c, p)), sign(orient3d(a, b, c, q)));
            if sq == 0 {
                degenerate = true;
                return;
            }
            if sp == 0 {
                on_surface = in_triangle(p, a, b, c);
                return;
            }
            if sp == sq {
                return;
            }
            let s = [
                sign(orient3d(p, q, a, b)),
                sign(orient3d(p, q, b, c)),
                sign(orient3d(p, q, c, a)),
            ];
            if s.contains(&1) && s.contains(&-1) {
                return;
            }
            if s.contains(&0) {
                degenerate = true;
            } else {
                odd = !odd;
            }
        });
        if on_surface {
            Some(true)
        } else if degenerate {
            None
        } else {
            Some(odd)
        }
    }

    /// Distance from `p` to the boundary surface, or `limit` when it is farther than that.
    pub fn boundary_distance(&self, p: [f64; 3], limit: f64) -> f64 {
        self.tree.nearest(p, limit, |t| {
            let [a, b, c] = self.triangles[t as usize].map(|v| self.vertices[v as usize]);
            norm(sub(p, closest_on_triangle(p, a, b, c)))
        })
    }
}

/// True when `p`, in the plane of the triangle, lies in it (closed), exactly: projected along
/// the triangle normal's largest axis, which keeps it non-degenerate.
fn in_triangle(p: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> bool {
    let n = cross(sub(b, a), sub(c, a));
    let [_, i, j] = super::facet3::projection_axes(n);
    let f = |x: [f64; 3]| [x[i], x[j]];
    let s = [
        sign(orient2d(f(a), f(b), f(p))),
        sign(orient2d(f(b), f(c), f(p))),
        sign(orient2d(f(c), f(a), f(p))),
    ];
    !(s.contains(&1) && s.contains(&-1))
}

/// The point of the triangle (a, b, c) closest to `p` (Ericson, Real-Time Collision
/// Detection, 5.1.5: the Voronoi region of a corner, an edge or the face).
pub(super) fn closest_on_triangle(p: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> [f64; 3] {
    let (ab, ac, ap) = (sub(b, a), sub(c, a), sub(p, a));
    let along =
        |o: [f64; 3], d: [f64; 3], t: f64| [o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]];
    let (d1, d2) = (dot(ab, ap), dot(ac, ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = sub(p, b);
    let (d3, d4) = (dot(ab, bp), dot(ac, bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return along(a, ab, d1 / (d1 - d3));
    }
    let cp = sub(p, c);
    let (d5, d6) = (dot(ab, cp), dot(ac, cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return along(a, ac, d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        return along(b, sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let den = 1.0 / (va + vb + vc);
    let (v, w) = (vb * den, vc * den);
    [
        a[0] + ab[0] * v + ac[0] * w,
        a[1] + ab[1] * v + ac[1] * w,
        a[2] + ab[2] * v + ac[2] * w,
    ]
}
