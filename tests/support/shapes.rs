//! Random inputs for the property tests, simple by construction: star polygons (vertices at
//! increasing angles about the origin, so no two edges cross) with star holes placed clear of
//! the outline and of each other, and size fields that are valid everywhere on them. The case
//! counts and the seed are set here, once.

#![allow(dead_code)]

use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, RngSeed};
use std::f64::consts::PI;

/// Cases per property, unless `PROPTEST_CASES` asks for more (a longer hunt).
pub const CASES_2D: u32 = 40;
pub const CASES_3D: u32 = 10;

/// Fixed, so that CI sees the same cases on every run.
pub const SEED: u64 = 0x6275_6262_6c65;

/// The runner's settings for a property of `cases` cases whose failures are kept in
/// `proptest-regressions/NAME.txt` (replayed first on every run).
pub fn config(cases: u32, regressions: &'static str) -> Config {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(cases);
    Config {
        cases,
        rng_seed: RngSeed::Fixed(SEED),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(regressions))),
        // A failing mesh is slow to shrink; a few hundred steps find a small one.
        max_shrink_iters: 256,
        ..Config::default()
    }
}

/// A star polygon: `n` vertices at angles 2 pi i / n + rotation + a jitter of at most a
/// quarter of the angular step, at radii in [0.6, 1] of `radius`.
#[derive(Clone, Debug)]
pub struct Star {
    pub radii: Vec<f64>,
    pub jitter: Vec<f64>,
    pub rotation: f64,
}

impl Star {
    pub fn points(&self, centre: [f64; 2], radius: f64, counter_clockwise: bool) -> Vec<[f64; 2]> {
        let n = self.radii.len();
        let step = 2.0 * PI / n as f64;
        let mut p: Vec<[f64; 2]> = (0..n)
            .map(|i| {
                let a = self.rotation + step * (i as f64 + 0.25 * self.jitter[i]);
                let r = radius * self.radii[i];
                [centre[0] + r * a.cos(), centre[1] + r * a.sin()]
            })
            .collect();
        if !counter_clockwise {
            p.reverse();
        }
        p
    }

    /// The least distance from the centre to the outline: the edges' lines are at least
    /// min r cos(largest half step) away (steps are at most 1.5 times 2 pi / n).
    pub fn inradius(n: usize, radius: f64) -> f64 {
        0.6 * radius * (0.75 * 2.0 * PI / n as f64).cos()
    }
}

pub fn star(n: std::ops::RangeInclusive<usize>) -> impl Strategy<Value = Star> {
    n.prop_flat_map(|n| {
        (
            proptest::collection::vec(0.6..1.0f64, n),
            proptest::collection::vec(-1.0..1.0f64, n),
            0.0..(2.0 * PI),
        )
    })
    .prop_map(|(radii, jitter, rotation)| Star {
        radii,
        jitter,
        rotation,
    })
}

/// A hole: a small star polygon of 3 to 6 vertices, of either orientation.
#[derive(Clone, Debug)]
pub struct Hole {
    pub star: Star,
    /// Its radius as a share of the room it is given.
    pub scale: f64,
    pub counter_clockwise: bool,
}

pub fn hole() -> impl Strategy<Value = Hole> {
    (star(3..=6), 0.5..1.0f64, any::<bool>()).prop_map(|(star, scale, counter_clockwise)| Hole {
        star,
        scale,
        counter_clockwise,
    })
}

/// A polygon with holes: the outline a star of radius 1 about the origin with 5 to 10
/// vertices; up to two holes, centred 0.18 from the origin on opposite sides, of radius at
/// most 0.1, so that each is at least 0.06 from the outline and 0.16 from the other.
#[derive(Clone, Debug)]
pub struct Polygon {
    pub outer: Star,
    pub holes: Vec<Hole>,
    pub hole_angle: f64,
    /// Markers of the outer edges (1 to 4) and of each hole's edges (5, 6).
    pub markers: Vec<i32>,
}

pub fn polygon(n: std::ops::RangeInclusive<usize>, holes: usize) -> impl Strategy<Value = Polygon> {
    (
        star(n),
        proptest::collection::vec(hole(), 0..=holes),
        0.0..(2.0 * PI),
        proptest::collection::vec(1..=4i32, 10),
    )
        .prop_map(|(outer, holes, hole_angle, mut markers)| {
            markers.truncate(outer.radii.len());
            Polygon {
                outer,
                holes,
                hole_angle,
                markers,
            }
        })
}

impl Polygon {
    pub fn outer_points(&self) -> Vec<[f64; 2]> {
        self.outer.points([0.0, 0.0], 1.0, true)
    }

    pub fn hole_points(&self) -> Vec<Vec<[f64; 2]>> {
        let n = self.outer.radii.len();
        debug_assert!(Star::inradius(n, 1.0) > 0.18 + 0.1 + 0.05);
        self.holes
            .iter()
            .enumerate()
            .map(|(k, h)| {
                let a = self.hole_angle + PI * k as f64;
                let c = [0.18 * a.cos(), 0.18 * a.sin()];
                h.star.points(c, 0.1 * h.scale, h.counter_clockwise)
            })
            .collect()
    }

    /// The area, by the shoelace formula on the generated loops.
    pub fn area(&self) -> f64 {
        use super::invariants::polygon_area;
        polygon_area(&self.outer_points())
            - self
                .hole_points()
                .iter()
                .map(|h| polygon_area(h).abs())
                .sum::<f64>()
    }

    /// The `[geometry]` keys of a problem file (`outer`, `markers`, `holes`, `hole_markers`),
    /// inline as in 2D or inside `extrude = { ... }`.
    pub fn toml_keys(&self) -> Vec<String> {
        let (pts, ints) = (toml_points, toml_ints);
        let mut keys = vec![
            format!("outer = {}", pts(&self.outer_points())),
            format!("markers = {}", ints(&self.markers)),
        ];
        let holes = self.hole_points();
        if !holes.is_empty() {
            let hs: Vec<String> = holes.iter().map(|h| pts(h)).collect();
            let ms: Vec<String> = holes
                .iter()
                .enumerate()
                .map(|(k, h)| ints(&vec![5 + k as i32; h.len()]))
                .collect();
            keys.push(format!("holes = [{}]", hs.join(", ")));
            keys.push(format!("hole_markers = [{}]", ms.join(", ")));
        }
        keys
    }
}

/// A loop as a TOML array of `[x, y]`.
pub fn toml_points(p: &[[f64; 2]]) -> String {
    let v: Vec<String> = p
        .iter()
        .map(|q| format!("[{:?}, {:?}]", q[0], q[1]))
        .collect();
    format!("[{}]", v.join(", "))
}

/// Markers as a TOML array.
pub fn toml_ints(m: &[i32]) -> String {
    let v: Vec<String> = m.iter().map(|x| x.to_string()).collect();
    format!("[{}]", v.join(", "))
}

/// A size field valid (positive, finite) everywhere in the box [-1, 1]^D: uniform, linear,
/// radial about a point (steep, so the grading works) or a smoothed step, with a grading limit.
#[derive(Clone, Debug)]
pub enum Size {
    Uniform(f64),
    /// a + b . x with |b_k| <= a / 4: at least a / 4 in the box.
    Linear(f64, [f64; 3]),
    /// min(top, h0 + slope |x - c|).
    Radial {
        h0: f64,
        slope: f64,
        top: f64,
        centre: [f64; 3],
    },
    /// lo to hi across x = at, over a width of 1 / sharpness.
    Step {
        lo: f64,
        hi: f64,
        at: f64,
        sharpness: f64,
    },
}

/// A size field for a domain about 2 across, with h between about `scale / 4` and `scale`.
pub fn size(scale: f64) -> impl Strategy<Value = (Size, f64)> {
    let s = scale;
    let kind = prop_oneof![
        (0.5 * s..s).prop_map(Size::Uniform),
        (0.6 * s..s, proptest::array::uniform3(-1.0..1.0f64))
            .prop_map(|(a, b)| Size::Linear(a, b.map(|x| x * a / 4.0))),
        (
            0.15 * s..0.5 * s,
            0.1..3.0f64,
            0.6 * s..s,
            proptest::array::uniform3(-0.8..0.8f64)
        )
            .prop_map(|(h0, slope, top, centre)| Size::Radial {
                h0,
                slope,
                top,
                centre
            }),
        (0.25 * s..0.5 * s, 0.6 * s..s, -0.6..0.6f64, 1.0..100.0f64).prop_map(
            |(lo, hi, at, sharpness)| Size::Step {
                lo,
                hi,
                at,
                sharpness
            }
        ),
    ];
    (kind, 0.15..0.6f64)
}

impl Size {
    /// The `[size]` keys of a problem file, in dimension `d`.
    pub fn toml_keys(&self, grading: f64, d: usize) -> Vec<String> {
        let h = match self {
            Size::Uniform(h) => return vec![format!("h = {h:?}")],
            Size::Linear(a, b) => {
                let mut e = format!("{a:?} + {:?}*x + {:?}*y", b[0], b[1]);
                if d == 3 {
                    e += &format!(" + {:?}*z", b[2]);
                }
                e
            }
            Size::Radial {
                h0,
                slope,
                top,
                centre: c,
            } => {
                let mut r = format!("(x - {:?})^2 + (y - {:?})^2", c[0], c[1]);
                if d == 3 {
                    r += &format!(" + (z - {:?})^2", c[2]);
                }
                format!("min({top:?}, {h0:?} + {slope:?}*sqrt({r}))")
            }
            Size::Step {
                lo,
                hi,
                at,
                sharpness,
            } => format!(
                "{lo:?} + {:?}*max(0, min(1, {sharpness:?}*(x - {at:?})))",
                hi - lo
            ),
        };
        vec![format!("expr = \"{h}\""), format!("grading = {grading:?}")]
    }
}
