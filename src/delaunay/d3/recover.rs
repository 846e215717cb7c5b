//! placeholder
/// x
pub struct Conforming;
/// x
pub struct ConformingOptions;
/// x
pub fn conforming_tetrahedralization() {}
