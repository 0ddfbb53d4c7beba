//! What a block of pairs books in one force pass ([`super::pairs::block_lengths`]), kept apart
//! from the pairs so that the threads can each fill their own and the pass take them in block
//! order.

/// Why the pair pass stopped at a pair.
#[derive(Clone, Copy, Debug)]
pub enum Stop {
    /// The centres of (i, j) coincide.
    Coincide(u32, u32),
    /// (i, j) overlap past the limit, at this approach (m).
    Overlap(u32, u32, f64),
}

/// What a pair did for the first time at this evaluation.
#[derive(Clone, Copy, Debug)]
pub struct Event {
    /// The pair's lower index.
    pub i: u32,
    /// Its higher index.
    pub j: u32,
    /// It touched.
    pub touched: bool,
    /// It carried a real load.
    pub loaded: bool,
    /// It went onto the plastic branch.
    pub yielded: bool,
}

/// What a block of pairs books, taken into the store and the accounts in block order: the sums
/// of its dissipations (each over the block in pair order, from zero: friction, and the normal
/// law's into its account), its largest approach, the pairs that first touched, carried a load
/// or yielded, and where it stopped, if it did.
#[derive(Clone, Debug, Default)]
pub struct Tally {
    /// `E_d` of the block's springs (J).
    pub friction: f64,
    /// The normal law's dissipation, for its account (J).
    pub normal: f64,
    /// The block's largest approach (m).
    pub max_approach: f64,
    /// What its pairs did for the first time, in pair order.
    pub events: Vec<Event>,
    /// Where it stopped, if it did.
    pub stop: Option<Stop>,
}

impl Tally {
    /// Empty, for the next block.
    pub fn clear(&mut self) {
        self.friction = 0.0;
        self.normal = 0.0;
        self.max_approach = 0.0;
        self.events.clear();
        self.stop = None;
    }
}
