//! The implicit step's linear solve: `(C/dt + G) x = b` for the network's
//! conductance matrix, once per internal step.
//!
//! The matrix is symmetric positive definite (capacities on the diagonal,
//! symmetric links, boundary conductances adding to the diagonal), so it needs
//! neither pivoting nor LU. A simplicial LDLᵀ in faer's approximate minimum
//! degree order, stored as plain compressed columns and solved by two tight
//! loops, is why this file exists: faer's general sparse LU spent most of an
//! emulator step in its two triangular solves and its row permutations (about
//! 55 % of the step under `perf`), and the step is the bound on `fsid serve`'s
//! throughput. The factorization is the up-looking algorithm of Davis's LDL
//! (ACM TOMS 31, 2005): one elimination-tree walk per row.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::amd;
use faer::sparse::SymbolicSparseColMatRef;

/// `P A Pᵀ = L D Lᵀ` with `L` unit lower triangular, kept by columns.
#[derive(Debug, Clone)]
pub struct Ldl {
    /// `order[k]`: the original index of the `k`-th eliminated unknown.
    order: Vec<usize>,
    /// Start of each column of `L` in `rows` and `values` (n + 1 entries).
    starts: Vec<usize>,
    rows: Vec<usize>,
    values: Vec<f64>,
    /// `1 / D`: a product is cheaper than a division in the solve.
    inverse_diagonal: Vec<f64>,
    /// `L`'s entries as one list in column order, for the solve (see [`Entry`]).
    entries: Vec<Entry>,
    /// The right-hand side in elimination order.
    work: Vec<f64>,
}

/// One entry of `L` below the diagonal, `L[row][column] = value`. The solve
/// runs over them as one flat list: a loop per column (most have one or two
/// entries, some none) cost a mispredicted branch at nearly every column.
#[derive(Debug, Clone, Copy)]
struct Entry {
    row: u32,
    column: u32,
    value: f64,
}

/// Why a matrix has no LDLᵀ here.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LdlError {
    /// An entry names an unknown at or beyond `n`, or is not finite.
    #[error("entry ({0}, {1}) is out of range or not finite")]
    Entry(usize, usize),
    /// A pivot was not positive: the matrix is not positive definite.
    #[error("pivot of unknown {0} is not positive")]
    NotPositive(usize),
    /// faer's ordering refused the pattern.
    #[error("fill-reducing ordering failed: {0}")]
    Ordering(String),
}

impl Ldl {
    /// Factorises the symmetric `n x n` matrix given by `entries` (row, column,
    /// value; duplicates summed; each off-diagonal entry given once, on either side).
    pub fn factorise(n: usize, entries: &[(usize, usize, f64)]) -> Result<Ldl, LdlError> {
        let mut full = vec![Vec::new(); n];
        for &(i, j, v) in entries {
            if i >= n || j >= n || !v.is_finite() {
                return Err(LdlError::Entry(i, j));
            }
            full[j].push((i, v));
            if i != j {
                full[i].push((j, v));
            }
        }
        let fill_reducing = minimum_degree(n, &full)?;
        let tree = elimination_tree(&upper_in(&fill_reducing, &full)).0;
        // The same elimination, its columns renumbered by height in the tree:
        // any order that keeps descendants first has the same fill (Liu 1990),
        // and this one puts independent columns (the walls' chains, side by
        // side) next to each other, so that the processor overlaps them in the
        // solve instead of waiting on one chain's dependencies.
        let order: Vec<usize> = by_height(&tree).iter().map(|&k| fill_reducing[k]).collect();
        let upper = upper_in(&order, &full);
        let (parent, count) = elimination_tree(&upper);
        let mut ldl = Ldl::with_counts(order, &count);
        ldl.numeric(&upper, &parent)?;
        Ok(ldl)
    }

    /// Room for `L` with `count[j]` entries below the diagonal of column `j`.
    fn with_counts(order: Vec<usize>, count: &[usize]) -> Ldl {
        let n = count.len();
        let mut starts = Vec::with_capacity(n + 1);
        starts.push(0);
        for c in count {
            starts.push(starts.last().copied().unwrap_or(0) + c);
        }
        let nnz = starts[n];
        Ldl {
            order,
            starts,
            rows: vec![0; nnz],
            values: vec![0.0; nnz],
            inverse_diagonal: vec![0.0; n],
            entries: Vec::new(),
            work: vec![0.0; n],
        }
    }

    /// The values of `L` and `D` (Davis's `ldl_numeric`, up-looking by rows).
    fn numeric(&mut self, upper: &[Vec<(usize, f64)>], parent: &[usize]) -> Result<(), LdlError> {
        let n = upper.len();
        let mut filled = vec![0usize; n];
        let mut flag = vec![usize::MAX; n];
        let mut pattern = vec![0usize; n];
        let mut y = vec![0.0; n];
        let mut diagonal = vec![0.0; n];
        for (k, col) in upper.iter().enumerate() {
            let mut top = n;
            flag[k] = k;
            for &(row, v) in col {
                y[row] += v;
                let mut len = 0;
                let mut i = row;
                while i < k && flag[i] != k {
                    pattern[len] = i;
                    len += 1;
                    flag[i] = k;
                    i = parent[i];
                }
                while len > 0 {
                    len -= 1;
                    top -= 1;
                    pattern[top] = pattern[len];
                }
            }
            let mut d = y[k];
            y[k] = 0.0;
            for &i in &pattern[top..n] {
                let yi = y[i];
                y[i] = 0.0;
                let (start, end) = (self.starts[i], self.starts[i] + filled[i]);
                for p in start..end {
                    y[self.rows[p]] -= self.values[p] * yi;
                }
                let l = yi / diagonal[i];
                d -= l * yi;
                self.rows[end] = k;
                self.values[end] = l;
                filled[i] += 1;
            }
            if !(d > 0.0 && d.is_finite()) {
                return Err(LdlError::NotPositive(self.order[k]));
            }
            diagonal[k] = d;
            self.inverse_diagonal[k] = 1.0 / d;
        }
        self.entries = self.flat_entries();
        Ok(())
    }

    /// `L`'s columns as one list, column by column; within a column the rows
    /// backwards, so that the backward pass, reading the list from its end,
    /// subtracts in the stored order (the forward pass updates distinct rows
    /// within a column: its order there changes nothing).
    fn flat_entries(&self) -> Vec<Entry> {
        let index = |i: usize| u32::try_from(i).expect("fewer than 2^32 unknowns");
        (0..self.inverse_diagonal.len())
            .flat_map(|j| {
                (self.starts[j]..self.starts[j + 1])
                    .rev()
                    .map(move |p| Entry {
                        row: index(self.rows[p]),
                        column: index(j),
                        value: self.values[p],
                    })
            })
            .collect()
    }

    /// Overwrites `b` with the solution of `A x = b`: `L`, then `D`, then
    /// `Lᵀ`, each subtraction in the order of the column-by-column loops
    /// (the same rounding).
    pub fn solve_in_place(&mut self, b: &mut [f64]) {
        let x = &mut self.work;
        for (xk, &i) in x.iter_mut().zip(&self.order) {
            *xk = b[i];
        }
        // An entry reads x[column] once every entry of an earlier column has updated it.
        assert_eq!(x.len(), self.inverse_diagonal.len());
        for e in &self.entries {
            // SAFETY: every entry's row and column are below n = x.len() (flat_entries).
            unsafe {
                *x.get_unchecked_mut(e.row as usize) -=
                    e.value * *x.get_unchecked(e.column as usize);
            }
        }
        for (xk, d) in x.iter_mut().zip(&self.inverse_diagonal) {
            *xk *= d;
        }
        // Backwards: x[row] is final once the later columns are done.
        for e in self.entries.iter().rev() {
            // SAFETY: as above.
            unsafe {
                *x.get_unchecked_mut(e.column as usize) -=
                    e.value * *x.get_unchecked(e.row as usize);
            }
        }
        for (xk, &i) in x.iter().zip(&self.order) {
            b[i] = *xk;
        }
    }
}

/// The upper triangle of `P A Pᵀ` by columns for the elimination `order`
/// (`order[k]`: the unknown eliminated `k`-th).
fn upper_in(order: &[usize], full: &[Vec<(usize, f64)>]) -> Vec<Vec<(usize, f64)>> {
    let n = order.len();
    let mut position = vec![0; n];
    for (k, &i) in order.iter().enumerate() {
        position[i] = k;
    }
    let mut upper = vec![Vec::new(); n];
    for (j, col) in full.iter().enumerate() {
        for &(i, v) in col {
            let (pi, pj) = (position[i], position[j]);
            if pi <= pj {
                upper[pj].push((pi, v));
            }
        }
    }
    upper
}

/// The elimination tree (`usize::MAX` at a root) and the column counts of
/// `L` below the diagonal (Davis's `ldl_symbolic`).
fn elimination_tree(upper: &[Vec<(usize, f64)>]) -> (Vec<usize>, Vec<usize>) {
    let n = upper.len();
    let mut parent = vec![usize::MAX; n];
    let mut flag = vec![usize::MAX; n];
    let mut count = vec![0usize; n];
    for (k, col) in upper.iter().enumerate() {
        flag[k] = k;
        for &(row, _) in col {
            let mut i = row;
            while i < k && flag[i] != k {
                if parent[i] == usize::MAX {
                    parent[i] = k;
                }
                count[i] += 1;
                flag[i] = k;
                i = parent[i];
            }
        }
    }
    (parent, count)
}

/// The columns sorted by height in the tree `parent` (leaves 0; a parent one
/// above its highest child); a column comes after all its descendants.
fn by_height(parent: &[usize]) -> Vec<usize> {
    let n = parent.len();
    let mut height = vec![0usize; n];
    // A parent's index exceeds its children's, so one pass upward suffices.
    for j in 0..n {
        if parent[j] < n {
            height[parent[j]] = height[parent[j]].max(height[j] + 1);
        }
    }
    let mut schedule: Vec<usize> = (0..n).collect();
    schedule.sort_by_key(|&j| (height[j], j));
    schedule
}

/// faer's approximate minimum degree order of the pattern of `full`.
fn minimum_degree(n: usize, full: &[Vec<(usize, f64)>]) -> Result<Vec<usize>, LdlError> {
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::new();
    col_ptr.push(0usize);
    for col in full {
        let mut rows: Vec<usize> = col.iter().map(|&(i, _)| i).collect();
        rows.sort_unstable();
        rows.dedup();
        row_idx.extend(rows);
        col_ptr.push(row_idx.len());
    }
    let pattern = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
    let mut perm = vec![0usize; n];
    let mut perm_inv = vec![0usize; n];
    let mut buffer = MemBuffer::new(amd::order_scratch::<usize>(n, row_idx.len()));
    amd::order(
        &mut perm,
        &mut perm_inv,
        pattern,
        amd::Control::default(),
        MemStack::new(&mut buffer),
    )
    .map_err(|e| LdlError::Ordering(format!("{e:?}")))?;
    Ok(perm)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A chain with a closing link and a dense-ish corner: every row of the
    /// product with the solution must give the right-hand side back.
    #[test]
    fn solves_a_symmetric_positive_definite_system() {
        let n = 40;
        let mut entries = Vec::new();
        for i in 0..n {
            entries.push((i, i, 4.0 + (i % 3) as f64));
        }
        for i in 0..n - 1 {
            entries.push((i, i + 1, -1.0));
        }
        entries.push((0, n - 1, -0.5));
        for i in 30..n {
            for j in (i + 1)..n {
                entries.push((j, i, -0.05));
            }
        }
        entries.push((7, 7, 1.0)); // a duplicate, summed
        let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let mut x = b.clone();
        let mut ldl = Ldl::factorise(n, &entries).unwrap();
        ldl.solve_in_place(&mut x);
        let mut ax = vec![0.0; n];
        for &(i, j, v) in &entries {
            ax[i] += v * x[j];
            if i != j {
                ax[j] += v * x[i];
            }
        }
        for (r, s) in ax.iter().zip(&b) {
            assert!((r - s).abs() < 1e-13, "{r} against {s}");
        }
    }

    #[test]
    fn refuses_a_matrix_that_is_not_positive_definite() {
        let entries = [(0, 0, 1.0), (1, 1, 1.0), (0, 1, 2.0)];
        assert!(matches!(
            Ldl::factorise(2, &entries),
            Err(LdlError::NotPositive(_))
        ));
        assert_eq!(
            Ldl::factorise(2, &[(0, 2, 1.0)]).unwrap_err(),
            LdlError::Entry(0, 2)
        );
    }
}
