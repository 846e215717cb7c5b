//! The adaptive loop of the paper's section 3.2: from the estimated element errors to the next
//! size field. `sizes` holds the pure functions (refinement index eq. 15, new sizes eq. 16,
//! nodal sizes for a background field).

pub mod adaptive;
pub mod sizes;

pub use sizes::{
    element_size, element_sizes, equidistributed_sizes, new_element_sizes, nodal_sizes,
    nodal_sizes_with, refinement_indices, sizes_by_rule, NodalRule, SizeParams, SizeRule,
};
