//! A problem whose size field is a function evaluated in batches (`size=f` from Python): the
//! function sampled over the domain's box (`size::sampled`), then limited and graded as the
//! problem file's own fields are.

use super::problem::{check_max_elements, Domain, Problem};
use crate::size::sampled::{self, BatchFn};
use crate::size::{count, SizeField};
use crate::Result;

/// Nodes of the sampling grid at most: 2^20 values of h, a few tens of megabytes with the
/// background's simplices and index, and a small part of the meshing's time.
pub const MAX_SAMPLES: usize = 1 << 20;

impl Problem {
    /// This problem with its size field replaced by the function `f2` (2D) or `f3` (3D) of
    /// points, called on batches of at most [`sampled::BATCH`] points, sampled on a grid over
    /// the domain's box and interpolated linearly; then checked against the element limit and
    /// graded at the problem's `grading`. `origin` names the function in errors.
    pub fn with_sampled_size(
        mut self,
        f2: &mut BatchFn<'_, 2>,
        f3: &mut BatchFn<'_, 3>,
        origin: &str,
    ) -> Result<Problem> {
        let limit = self.packing.max_bubbles.saturating_mul(4);
        let t = std::time::Instant::now();
        let (size, estimate) = match &self.domain {
            Domain::D2(d) => {
                let (lo, hi) = d.bounding_box();
                let bg = sampled::sampled(lo, hi, f2, MAX_SAMPLES, origin)?;
                let size = SizeField::background2(bg, origin);
                let estimate = count::estimated_elements_2d(d, &size, self.grading);
                check_max_elements(estimate, self.max_elements)?;
                (size.graded_2d(d, self.grading, limit)?, estimate)
            }
            Domain::D3(d) => {
                let (lo, hi) = d.bounding_box();
                let bg = sampled::sampled(lo, hi, f3, MAX_SAMPLES, origin)?;
                let size = SizeField::background3(bg, origin);
                let estimate = count::estimated_elements_3d(d, &size, self.grading);
                check_max_elements(estimate, self.max_elements)?;
                (size.graded_3d(d, self.grading, limit)?, estimate)
            }
        };
        self.size = size;
        self.estimated_elements = estimate;
        self.seconds_size = t.elapsed().as_secs_f64();
        Ok(self)
    }
}
