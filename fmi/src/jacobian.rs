//! The integrator's Jacobian and its iteration matrix `I - c J`: dense by
//! default; sparse when the FMU's ModelStructure lists each derivative's
//! dependencies. Sparse, the columns that share no row are perturbed
//! together (Curtis, Powell and Reid 1974: a wall of 200 layers needs 3
//! derivative calls, not 200) and faer's sparse LU factors the matrix (a
//! building model's network has a few links per node).

use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use faer::Mat;
use nalgebra::{DMatrix, DVector};

/// Which entries may be nonzero, and the columns that can be perturbed together.
#[derive(Debug, Clone, PartialEq)]
pub struct Sparsity {
    /// For each column, the rows where it may be nonzero.
    pub columns: Vec<Vec<usize>>,
    /// Columns with no row in common, one group per derivative call.
    pub groups: Vec<Vec<usize>>,
}

impl Sparsity {
    /// From each row's columns (a derivative's dependencies on the states);
    /// the diagonal is always included.
    pub fn from_rows(rows: &[Vec<usize>]) -> Self {
        let n = rows.len();
        let mut columns = vec![Vec::new(); n];
        for (r, cols) in rows.iter().enumerate() {
            for &c in cols.iter().chain(std::iter::once(&r)) {
                if c < n && !columns[c].contains(&r) {
                    columns[c].push(r);
                }
            }
        }
        // Greedy colouring: a column takes the first group none of whose
        // columns shares a row with it.
        let mut groups: Vec<Vec<usize>> = Vec::new();
        let mut rows_of_group: Vec<Vec<bool>> = Vec::new();
        for (c, rows) in columns.iter().enumerate() {
            let free = rows_of_group
                .iter()
                .position(|taken| rows.iter().all(|&r| !taken[r]));
            let g = free.unwrap_or_else(|| {
                groups.push(Vec::new());
                rows_of_group.push(vec![false; n]);
                groups.len() - 1
            });
            groups[g].push(c);
            rows.iter().for_each(|&r| rows_of_group[g][r] = true);
        }
        Self { columns, groups }
    }
}

/// The Jacobian of the derivatives, dense or on the sparsity pattern.
pub enum Jacobian {
    /// Every entry, states x states.
    Dense(DMatrix<f64>),
    /// (row, column, value) for the entries of the sparsity pattern.
    Sparse {
        /// The number of states.
        n: usize,
        /// The entries.
        entries: Vec<(usize, usize, f64)>,
    },
}

/// The factored iteration matrix.
pub enum Factor {
    /// nalgebra's dense LU.
    Dense(nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>),
    /// Boxed: faer's sparse LU is a few hundred bytes, the dense one a few words.
    Sparse(Box<faer::sparse::linalg::solvers::Lu<usize, f64>>),
}

impl Jacobian {
    /// `I - c J`, factored; None when it is singular.
    pub fn factor(&self, c: f64) -> Option<Factor> {
        match self {
            Jacobian::Dense(j) => {
                let m = DMatrix::identity(j.nrows(), j.ncols()) - j * c;
                Some(Factor::Dense(m.lu()))
            }
            Jacobian::Sparse { n, entries } => {
                let mut triplets: Vec<Triplet<usize, usize, f64>> = entries
                    .iter()
                    .map(|&(r, col, v)| Triplet::new(r, col, -c * v))
                    .collect();
                // Duplicates are summed: the identity joins the diagonal entries.
                triplets.extend((0..*n).map(|i| Triplet::new(i, i, 1.0)));
                let m =
                    SparseColMat::<usize, f64>::try_new_from_triplets(*n, *n, &triplets).ok()?;
                m.sp_lu().ok().map(|lu| Factor::Sparse(Box::new(lu)))
            }
        }
    }
}

impl Factor {
    /// The solution of `A x = b`, None where the matrix is singular.
    pub fn solve(&self, b: &DVector<f64>) -> Option<DVector<f64>> {
        match self {
            Factor::Dense(lu) => lu.solve(b),
            Factor::Sparse(lu) => {
                let mut x = Mat::<f64>::from_fn(b.len(), 1, |i, _| b[i]);
                lu.solve_in_place(&mut x);
                let v = DVector::from_fn(b.len(), |i, _| x[(i, 0)]);
                v.iter().all(|x| x.is_finite()).then_some(v)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tridiagonal_pattern_needs_three_groups() {
        let rows: Vec<Vec<usize>> = (0..10usize)
            .map(|i| (i.saturating_sub(1)..(i + 2).min(10)).collect())
            .collect();
        let s = Sparsity::from_rows(&rows);
        assert_eq!(s.groups.len(), 3);
        assert_eq!(s.groups[0], [0, 3, 6, 9]);
        assert_eq!(s.columns[4], [3, 4, 5]);
    }

    #[test]
    fn sparse_and_dense_factors_solve_alike() {
        let entries = vec![
            (0, 0, -2.0),
            (0, 1, 1.0),
            (1, 0, 1.0),
            (1, 1, -2.0),
            (2, 2, -1.0),
        ];
        let mut dense = DMatrix::zeros(3, 3);
        for &(r, c, v) in &entries {
            dense[(r, c)] = v;
        }
        let b = DVector::from_column_slice(&[1.0, 2.0, 3.0]);
        let x1 = Jacobian::Sparse { n: 3, entries }
            .factor(0.5)
            .unwrap()
            .solve(&b)
            .unwrap();
        let x2 = Jacobian::Dense(dense)
            .factor(0.5)
            .unwrap()
            .solve(&b)
            .unwrap();
        assert!((x1 - x2).amax() < 1e-14);
    }
}
