//! Size fields h(x), the target edge length, which sets each bubble's diameter: uniform, a
//! compiled expression, or a background mesh with nodal sizes (the adaptive loop's output, eq. 16),
//! optionally graded so that |grad h| stays under a bound, as Gmsh's and mmg's `hgrad` do.

pub mod background;
pub mod count;
pub mod expr;
pub mod features;
pub mod features3;
pub mod graded;
mod graded3;
mod raster;
pub mod sampled;

use crate::{Error, Result};
pub use background::Background;
pub use expr::{Expr, ExprError};
pub use features::Features;
pub use graded::Graded;

/// The default limit on |grad h| (the contract's `grading = 0.3`).
pub const DEFAULT_GRADING: f64 = 0.3;

/// A target edge length h(x) over a 2D or 3D domain.
#[derive(Clone, Debug)]
pub struct SizeField {
    kind: Kind,
    /// Where the field came from, for error messages (`size.h`, `size.expr`, a file name).
    pub origin: String,
}

#[derive(Clone, Debug)]
enum Kind {
    Uniform(f64),
    Expr(Expr),
    /// A 2D expression capped where it is steeper than the grading limit (`graded`).
    Graded(Graded),
    /// The same in 3D (`graded3`).
    Graded3(Graded<3>),
    Background2(Background<2>),
    Background3(Background<3>),
    /// A 2D field capped by the geometry's small features.
    Featured(Box<SizeField>, std::sync::Arc<Features>),
    /// A 3D field capped by the geometry's small features (`features3`).
    Featured3(Box<SizeField>, std::sync::Arc<Features<3>>),
    /// A field of space read in a plane: a 2D point is the 3D point `frame.to_space(p)`.
    OnPlane(std::sync::Arc<SizeField>, crate::geometry::PlaneFrame),
}

impl SizeField {
    /// A uniform size; `h` must be positive and finite.
    pub fn uniform(h: f64) -> Result<Self> {
        if !(h > 0.0 && h.is_finite()) {
            return Err(Error::input(format!(
                "size.h: {h} is not a positive finite length"
            )));
        }
        Ok(SizeField {
            kind: Kind::Uniform(h),
            origin: "size.h".into(),
        })
    }

    /// A size given by an expression in x, y (and z).
    pub fn expr(e: Expr) -> Self {
        if let Some(c) = e.constant() {
            if c > 0.0 && c.is_finite() {
                return SizeField {
                    kind: Kind::Uniform(c),
                    origin: "size.expr".into(),
                };
            }
        }
        SizeField {
            kind: Kind::Expr(e),
            origin: "size.expr".into(),
        }
    }

    /// A size interpolated linearly on a 2D background mesh.
    pub fn background2(bg: Background<2>, origin: impl Into<String>) -> Self {
        SizeField {
            kind: Kind::Background2(bg),
            origin: origin.into(),
        }
    }

    /// A size interpolated linearly on a 3D background mesh.
    pub fn background3(bg: Background<3>, origin: impl Into<String>) -> Self {
        SizeField {
            kind: Kind::Background3(bg),
            origin: origin.into(),
        }
    }

    /// The field `base` of space read in the plane of `frame`: h at a 2D point `p` is h at
    /// `frame.to_space(p)`, so that a 3D facet is packed by the 2D packer in its own plane.
    /// Uniform stays uniform.
    pub fn on_plane(
        base: std::sync::Arc<SizeField>,
        frame: crate::geometry::PlaneFrame,
    ) -> SizeField {
        let origin = base.origin.clone();
        let kind = match base.as_uniform() {
            Some(h) => Kind::Uniform(h),
            None => Kind::OnPlane(base, frame),
        };
        SizeField { kind, origin }
    }

    /// The uniform value, when the field is uniform.
    pub fn as_uniform(&self) -> Option<f64> {
        match self.kind {
            Kind::Uniform(h) => Some(h),
            _ => None,
        }
    }

    /// h at a point of dimension `D` (unchecked: may be non-positive or NaN for a bad field).
    #[inline]
    pub fn h<const D: usize>(&self, p: &[f64; D]) -> f64 {
        self.h_near(p, 0.0)
    }

    /// h at a point where it is expected to be about `hint` (0 when unknown): the same value,
    /// found faster on a background mesh.
    #[inline]
    pub fn h_near<const D: usize>(&self, p: &[f64; D], hint: f64) -> f64 {
        match &self.kind {
            Kind::Uniform(h) => *h,
            Kind::Expr(e) => e.eval_at(p),
            Kind::Graded(g) => {
                if D == 2 {
                    g.eval([p[0], p[1]])
                } else {
                    g.expr.eval_at(p)
                }
            }
            Kind::Graded3(g) => {
                if D == 3 {
                    g.eval([p[0], p[1], p[2]])
                } else {
                    g.expr.eval_at(p)
                }
            }
            Kind::Background2(b) => b.eval_slice(p, hint),
            Kind::Background3(b) => b.eval_slice(p, hint),
            Kind::OnPlane(base, frame) => {
                if D == 2 {
                    base.h_near(&frame.to_space([p[0], p[1]]), hint)
                } else {
                    base.h_near(p, hint)
                }
            }
            Kind::Featured(base, f) => {
                let h = base.h_near(p, hint);
                if D == 2 {
                    f.cap([p[0], p[1]], h)
                } else {
                    h
                }
            }
            Kind::Featured3(base, f) => {
                let h = base.h_near(p, hint);
                if D == 3 {
                    f.cap([p[0], p[1], p[2]], h)
                } else {
                    h
                }
            }
        }
    }

    /// h at a point, or the error that names the field and the point where it is not a
    /// positive finite length.
    pub fn h_checked<const D: usize>(&self, p: &[f64; D]) -> Result<f64> {
        self.h_checked_near(p, 0.0)
    }

    /// [`SizeField::h_checked`] with a hint of the expected size (see [`SizeField::h_near`]).
    pub fn h_checked_near<const D: usize>(&self, p: &[f64; D], hint: f64) -> Result<f64> {
        let h = self.h_near(p, hint);
        if h > 0.0 && h.is_finite() {
            Ok(h)
        } else {
            let at: Vec<String> = p.iter().map(|c| format!("{c}")).collect();
            Err(Error::input(format!(
                "{}: h = {h} at ({}); sizes must be positive and finite",
                self.origin,
                at.join(", ")
            )))
        }
    }

    /// This field capped by the small features of `domain` (see [`features`]), graded at
    /// `grading`; `None` when no feature is smaller than h, so the field is used unchanged.
    /// At most `limit` boundary samples.
    pub fn with_features_2d(
        &self,
        domain: &crate::geometry::Domain2,
        grading: f64,
        limit: usize,
    ) -> Result<Option<SizeField>> {
        Ok(
            features::boundary_features(domain, self, grading, limit)?.map(|f| SizeField {
                origin: self.origin.clone(),
                kind: Kind::Featured(Box::new(self.clone()), std::sync::Arc::new(f)),
            }),
        )
    }

    /// This field capped by the small features of the 3D `domain` (see [`features3`]), graded
    /// at `grading`; `None` when no feature is smaller than h, so the field is used unchanged.
    /// At most `limit` boundary samples.
    pub fn with_features_3d(
        &self,
        domain: &crate::geometry::Domain3,
        grading: f64,
        limit: usize,
    ) -> Result<Option<SizeField>> {
        Ok(
            features3::boundary_features_3d(domain, self, grading, limit)?.map(|f| SizeField {
                origin: self.origin.clone(),
                kind: Kind::Featured3(Box::new(self.clone()), std::sync::Arc::new(f)),
            }),
        )
    }

    /// Limits |grad h| to `grading` on a 2D domain, looking at h only inside it and on its
    /// boundary: an expression is sampled on a quadtree of the cells that meet the domain (at
    /// most `limit` leaves) and capped by cones where it is steeper than the limit, exact
    /// elsewhere (`graded`); a background mesh is graded along its edges.
    pub fn graded_2d(
        self,
        domain: &crate::geometry::Domain2,
        grading: f64,
        limit: usize,
    ) -> Result<Self> {
        match self.kind {
            Kind::Uniform(_) => Ok(self),
            Kind::Background2(mut b) => {
                b.grade(grading);
                Ok(SizeField {
                    kind: Kind::Background2(b),
                    origin: self.origin,
                })
            }
            Kind::Expr(e) => {
                let g = Graded::new(e, domain, grading, limit)
                    .map_err(|err| err.context(&self.origin))?;
                Ok(SizeField {
                    kind: Kind::Graded(g),
                    origin: self.origin,
                })
            }
            Kind::Graded(_)
            | Kind::Graded3(_)
            | Kind::Background3(_)
            | Kind::Featured(..)
            | Kind::Featured3(..)
            | Kind::OnPlane(..) => Ok(self),
        }
    }

    /// Limits |grad h| to `grading` on a 3D domain, looking at h only inside it and on its
    /// boundary (`graded3`): an expression is sampled on an octree of the cells that meet the
    /// domain (at most `limit` leaves) and capped by cones where it is steeper; a background
    /// mesh is graded along its edges.
    pub fn graded_3d(
        self,
        domain: &crate::geometry::Domain3,
        grading: f64,
        limit: usize,
    ) -> Result<Self> {
        match self.kind {
            Kind::Background3(mut b) => {
                b.grade(grading);
                Ok(SizeField {
                    kind: Kind::Background3(b),
                    origin: self.origin,
                })
            }
            Kind::Expr(e) => graded3::graded(e, domain, grading, limit)
                .map(|kind| SizeField {
                    kind,
                    origin: self.origin.clone(),
                })
                .map_err(|err| err.context(&self.origin)),
            _ => Ok(self),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_rejects_bad_sizes() {
        assert_eq!(
            SizeField::uniform(0.0).unwrap_err().to_string(),
            "size.h: 0 is not a positive finite length"
        );
        assert!(SizeField::uniform(f64::NAN).is_err());
        assert!(SizeField::uniform(-1.0).is_err());
        assert_eq!(SizeField::uniform(0.5).unwrap().h(&[0.3, 0.2]), 0.5);
    }

    #[test]
    fn checked_names_the_point() {
        let f = SizeField::expr(Expr::parse("x - 0.5").unwrap());
        assert_eq!(
            f.h_checked(&[0.25, 1.0]).unwrap_err().to_string(),
            "size.expr: h = -0.25 at (0.25, 1); sizes must be positive and finite"
        );
    }

    #[test]
    fn a_field_read_on_a_plane_is_the_field_at_the_lifted_point() {
        let frame = crate::geometry::PlaneFrame {
            origin: [0.1, 0.2, 0.3],
            u: [0.6, 0.8, 0.0],
            v: [0.0, 0.0, 1.0],
            normal: [0.8, -0.6, 0.0],
        };
        let base = SizeField::expr(Expr::parse("0.05 + 0.1*x + 0.2*y*z").unwrap());
        let on = SizeField::on_plane(std::sync::Arc::new(base.clone()), frame);
        for q in [[0.0, 0.0], [0.5, -0.25], [1.5, 2.0]] {
            assert_eq!(on.h(&q), base.h(&frame.to_space(q)));
        }
        let flat =
            SizeField::on_plane(std::sync::Arc::new(SizeField::uniform(0.3).unwrap()), frame);
        assert_eq!(flat.as_uniform(), Some(0.3));
    }

    #[test]
    fn gentle_expression_kept_steep_one_graded() {
        let sq = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let d = crate::geometry::Domain2::from_loops(vec![sq], vec![vec![1; 4]]).unwrap();
        let gentle = SizeField::expr(Expr::parse("0.05 + 0.1*x").unwrap());
        let g = gentle.graded_2d(&d, 0.3, 1 << 22).unwrap();
        assert!(matches!(&g.kind, Kind::Graded(g) if !g.is_graded()));
        assert_eq!(g.h(&[0.3, 0.2]), 0.05 + 0.1 * 0.3);
        // a jump from 0.01 to 0.2 across x = 0.5: grading must make it a ramp of slope <= 0.3
        let steep =
            SizeField::expr(Expr::parse("0.01 + 0.19*max(0, min(1, 1000*(x-0.5)))").unwrap());
        let g = steep.clone().graded_2d(&d, 0.3, 1 << 22).unwrap();
        assert!(matches!(&g.kind, Kind::Graded(g) if g.is_graded()));
        let h1 = g.h(&[0.52, 0.5]);
        assert!(
            h1 <= 0.01 + 0.3 * 0.03 + 1e-3,
            "graded h just past the jump: {h1}"
        );
        assert!((g.h(&[0.2, 0.5]) - 0.01).abs() < 1e-3);
        let far = g.h(&[0.99, 0.5]);
        assert!(far > 0.1 && far <= 0.2 + 1e-9, "{far}");
        // a graded field is never above the expression
        for i in 0..=200 {
            let p = [i as f64 / 200.0, 0.3];
            assert!(g.h(&p) <= steep.h(&p), "{p:?}");
        }
    }
}
