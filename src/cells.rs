//! Candidate pairs by a cell list: every pair of elements whose centres lie closer than
//! `cutoff`, each listed once as (i, j) with i < j, sorted — the order in which forces are summed,
//! so results do not depend on how the cells happened to be laid out.
//!
//! The grid covers the bounding box of the current positions with square cells of side at least
//! `cutoff`, enlarged when needed so that there are at most about four cells per element: an
//! element that flew far away costs a coarser grid, never unbounded memory.

/// All pairs (i, j), i < j, with `|x_i − x_j| < cutoff`, sorted.
pub fn close_pairs(x: &[f64], y: &[f64], cutoff: f64) -> Vec<(u32, u32)> {
    CellList::new(x, y, cutoff).pairs_of(0..x.len())
}

/// The elements sorted into square cells of side at least `cutoff`: what [`CellList::pairs_of`]
/// searches, for any run of elements (the threads each search their own).
pub struct CellList<'a> {
    x: &'a [f64],
    y: &'a [f64],
    cutoff_squared: f64,
    columns: usize,
    rows: usize,
    /// Each element's cell, (column, row).
    cells: Vec<(usize, usize)>,
    /// `members[start[c]..start[c + 1]]` lists cell c (row by row), with their positions.
    start: Vec<usize>,
    members: Vec<u32>,
    member_x: Vec<f64>,
    member_y: Vec<f64>,
}

impl<'a> CellList<'a> {
    /// The cell list of the elements at `x`, `y` for pairs closer than `cutoff`.
    pub fn new(x: &'a [f64], y: &'a [f64], cutoff: f64) -> Self {
        let count = x.len();
        // Without elements, one cell at the origin.
        let (min_x, max_x) = if count == 0 { (0.0, 0.0) } else { bounds(x) };
        let (min_y, max_y) = if count == 0 { (0.0, 0.0) } else { bounds(y) };
        let max_cells = 4.0 * count as f64 + 16.0;
        let mut side = cutoff;
        while ((max_x - min_x) / side + 1.0) * ((max_y - min_y) / side + 1.0) > max_cells {
            side *= 2.0;
        }
        let columns = ((max_x - min_x) / side) as usize + 1;
        let rows = ((max_y - min_y) / side) as usize + 1;
        let cell_of = |k: usize| {
            let column = ((x[k] - min_x) / side) as usize;
            let row = ((y[k] - min_y) / side) as usize;
            (column.min(columns - 1), row.min(rows - 1))
        };

        // Counting sort of the elements by cell.
        let mut start = vec![0usize; columns * rows + 1];
        let cells: Vec<(usize, usize)> = (0..count).map(cell_of).collect();
        for &(column, row) in &cells {
            start[row * columns + column + 1] += 1;
        }
        for c in 0..columns * rows {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut members = vec![0u32; count];
        let (mut member_x, mut member_y) = (vec![0.0; count], vec![0.0; count]);
        for (k, &(column, row)) in cells.iter().enumerate() {
            let c = row * columns + column;
            members[fill[c]] = k as u32;
            (member_x[fill[c]], member_y[fill[c]]) = (x[k], y[k]);
            fill[c] += 1;
        }
        CellList {
            x,
            y,
            cutoff_squared: cutoff * cutoff,
            columns,
            rows,
            cells,
            start,
            members,
            member_x,
            member_y,
        }
    }

    /// The pairs (i, j), i < j, closer than the cutoff whose i lies in `elements`, sorted.
    pub fn pairs_of(&self, elements: std::ops::Range<usize>) -> Vec<(u32, u32)> {
        // A dense packing in the plane has about three partners above each element.
        let mut pairs = Vec::with_capacity(3 * elements.len());
        let (x, y) = (self.x, self.y);
        let (columns, rows, start) = (self.columns, self.rows, &self.start);
        // Element by element in order, each one's partners sorted on their own (a handful):
        // the list comes out sorted without sorting it whole. The three cells of a row of
        // neighbours are consecutive in `members`, one run each. Every member of a run is
        // written and kept only if it is above i and close enough: a branch on either would be
        // mispredicted about every other time.
        for i in elements {
            let (column, row) = self.cells[i];
            let (left, right) = (column.saturating_sub(1), (column + 2).min(columns));
            let first = pairs.len();
            let mut kept = first;
            for near_row in row.saturating_sub(1)..(row + 2).min(rows) {
                let run = start[near_row * columns + left]..start[near_row * columns + right];
                pairs.resize(kept + run.len(), (0, 0));
                for m in run {
                    let j = self.members[m];
                    let (dx, dy) = (x[i] - self.member_x[m], y[i] - self.member_y[m]);
                    pairs[kept] = (i as u32, j);
                    kept +=
                        usize::from((j as usize > i) & (dx * dx + dy * dy < self.cutoff_squared));
                }
            }
            pairs.truncate(kept);
            pairs[first..].sort_unstable();
        }
        pairs
    }
}

fn bounds(values: &[f64]) -> (f64, f64) {
    values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_element_and_one_element_have_no_pairs() {
        assert!(close_pairs(&[], &[], 0.1).is_empty());
        assert!(close_pairs(&[0.5], &[0.5], 0.1).is_empty());
    }

    #[test]
    fn finds_exactly_the_brute_force_pairs() {
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let count = 700;
        let x: Vec<f64> = (0..count).map(|_| next()).collect();
        let mut y: Vec<f64> = (0..count).map(|_| 0.5 * next()).collect();
        y[3] = 1e6; // one element far away
        let cutoff = 0.03;
        let mut brute = Vec::new();
        for i in 0..count {
            for j in i + 1..count {
                let (dx, dy) = (x[i] - x[j], y[i] - y[j]);
                if dx * dx + dy * dy < cutoff * cutoff {
                    brute.push((i as u32, j as u32));
                }
            }
        }
        assert!(!brute.is_empty());
        assert_eq!(close_pairs(&x, &y, cutoff), brute);
        // Runs of elements searched apart, one after another, list the same pairs.
        let cells = CellList::new(&x, &y, cutoff);
        let pieces: Vec<(u32, u32)> = [0..1, 1..250, 250..250, 250..251, 251..700]
            .into_iter()
            .flat_map(|run| cells.pairs_of(run))
            .collect();
        assert_eq!(pieces, brute);
    }
}
