//! Sparse $LDL^\top$ factorization of the shifted stiffness $A(\sigma) = K - \sigma M$.
//!
//! The union sparsity pattern of $K$ and $M$ is analysed once (AMD ordering,
//! faer's simplicial or supernodal symbolic Cholesky); every shift reuses it and
//! only the numeric factorization is repeated. With $A(\sigma) = L D L^\top$
//! (unpivoted), Sylvester's law of inertia gives
//!
//! $$\#\{\text{negative } d_{ii}\} = \#\{\omega_j^2 < \sigma\},$$
//!
//! the Sturm count used by spectrum slicing. Shifts are in rad²/s².

use super::{check_matrix, Csc, ModalError};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt::factor::{LdltError, LdltRegularization};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, LdltRef, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::cholesky::{simplicial, supernodal};
use faer::sparse::{SymbolicSparseColMat, Triplet};
use faer::{Conj, MatMut, Par, Side};
use std::sync::Mutex;

/// Maximum number of shift perturbations after a zero pivot.
const MAX_PERTURBATIONS: usize = 8;

/// The pencil $(K, M)$ on a common sparsity pattern, with its symbolic factorization.
#[derive(Debug)]
pub struct ShiftPencil {
    pattern: SymbolicSparseColMat<usize>,
    k_val: Vec<f64>,
    m_val: Vec<f64>,
    symbolic: SymbolicCholesky<usize>,
    /// Scale of $|K_{ii}|/M_{ii}$ used for relative shift perturbations (rad²/s²).
    scale: f64,
    par: Par,
    /// Storage of dropped factors ($L$ and $D$, and $A(\sigma)$), reused by the next ones: a
    /// factor of the default model is 170 MB, and memory freshly mapped for each of the
    /// dozens of factorizations cost seconds of page faults.
    spare: Mutex<Vec<(Vec<f64>, Vec<f64>)>>,
}

/// Factors' storage kept for reuse: one per lane on two cores (a lane holds one factor at a
/// time).
const MAX_SPARE: usize = 2;

impl ShiftPencil {
    /// Merges the patterns of `k` and `m` (both full symmetric storage) and runs the
    /// symbolic analysis once with the AMD ordering.
    pub fn new(k: &Csc, m: &Csc, par: Par) -> Result<Self, ModalError> {
        let n = k.nrows();
        check_matrix(k, n, "K")?;
        check_matrix(m, n, "M")?;
        let mut trip = Vec::with_capacity(k.val().len() + m.val().len());
        for a in [k, m] {
            let s = a.symbolic();
            for j in 0..n {
                for &i in s.row_idx_of_col_raw(j) {
                    trip.push(Triplet::new(i, j, 1.0));
                }
            }
        }
        let union =
            Csc::try_new_from_triplets(n, n, &trip).map_err(|e| ModalError::Symbolic(format!("{e:?}")))?;
        let pattern = union
            .symbolic()
            .to_owned()
            .map_err(|e| ModalError::Symbolic(format!("{e:?}")))?;
        let k_val = scatter(&pattern, k);
        let m_val = scatter(&pattern, m);
        let symbolic = factorize_symbolic_cholesky(
            pattern.as_ref(),
            Side::Lower,
            SymmetricOrdering::Amd,
            Default::default(),
        )
        .map_err(|e| ModalError::Symbolic(format!("{e:?}")))?;
        let mut ratio_sum = 0.0;
        let mut cnt = 0usize;
        for j in 0..n {
            for p in pattern.col_range(j) {
                if pattern.row_idx()[p] == j && m_val[p] > 0.0 {
                    ratio_sum += k_val[p].abs() / m_val[p];
                    cnt += 1;
                }
            }
        }
        let scale = if cnt > 0 && ratio_sum > 0.0 {
            ratio_sum / cnt as f64
        } else {
            1.0
        };
        Ok(Self {
            pattern,
            k_val,
            m_val,
            symbolic,
            scale,
            par,
            spare: Mutex::new(Vec::new()),
        })
    }

    /// Storage for a factor: a spare one, or new. `values` is zeroed; `a_val` is overwritten.
    fn storage(&self) -> (Vec<f64>, Vec<f64>) {
        let spare = self.spare.lock().unwrap_or_else(|e| e.into_inner()).pop();
        match spare {
            Some((mut values, a_val)) => {
                values.fill(0.0);
                (values, a_val)
            }
            None => (vec![0.0; self.symbolic.len_val()], vec![0.0; self.k_val.len()]),
        }
    }

    fn give_back(&self, values: Vec<f64>, a_val: Vec<f64>) {
        let mut spare = self.spare.lock().unwrap_or_else(|e| e.into_inner());
        if spare.len() < MAX_SPARE && values.len() == self.symbolic.len_val() {
            spare.push((values, a_val));
        }
    }

    /// Dimension $n$.
    pub fn n(&self) -> usize {
        self.pattern.nrows()
    }

    /// Number of stored entries of $L$ (including the diagonal).
    pub fn nnz_l(&self) -> usize {
        self.symbolic.len_val()
    }

    /// Mean of $|K_{ii}|/M_{ii}$ (rad²/s²): a natural scale of the spectrum.
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// Parallelism used by factorizations and solves.
    pub fn par(&self) -> Par {
        self.par
    }
}

/// Values of `a` scattered onto `pattern` (a superset of its pattern).
fn scatter(pattern: &SymbolicSparseColMat<usize>, a: &Csc) -> Vec<f64> {
    let mut out = vec![0.0; pattern.row_idx().len()];
    let s = a.symbolic();
    for j in 0..pattern.ncols() {
        let range = pattern.col_range(j);
        let rows = &pattern.row_idx()[range.clone()];
        for (&i, &v) in s.row_idx_of_col_raw(j).iter().zip(a.val_of_col(j)) {
            if let Ok(pos) = rows.binary_search(&i) {
                out[range.start + pos] += v;
            }
        }
    }
    out
}

/// Numeric $LDL^\top$ of $K - \sigma M$ at one shift.
#[derive(Debug)]
pub struct ShiftedFactor<'a> {
    pencil: &'a ShiftPencil,
    values: Vec<f64>,
    /// $A(\sigma)$ on the pattern, kept with the factor only to be reused with its storage.
    a_val: Vec<f64>,
    sigma: f64,
    negative: usize,
}

impl<'a> ShiftedFactor<'a> {
    /// Factors $K - \sigma M$. On a zero pivot the shift is perturbed by a growing
    /// relative amount ($10^{-8}, 10^{-7}, \dots$ of $\max(|\sigma|, \text{scale})$)
    /// and refactored; [`Self::sigma`] reports the shift actually used.
    pub fn new(pencil: &'a ShiftPencil, sigma: f64) -> Result<Self, ModalError> {
        if !sigma.is_finite() {
            return Err(ModalError::InvalidOption {
                name: "sigma",
                value: format!("{sigma}"),
                allowed: "finite shift",
            });
        }
        let sym = &pencil.symbolic;
        let par = pencil.par;
        let mut mem = MemBuffer::try_new(sym.factorize_numeric_ldlt_scratch::<f64>(par, Default::default()))
            .map_err(|_| ModalError::Symbolic("out of memory for LDLᵀ workspace".into()))?;
        let (mut values, mut a_val) = pencil.storage();
        let mut s = sigma;
        for attempt in 0..=MAX_PERTURBATIONS {
            for ((a, &kv), &mv) in a_val.iter_mut().zip(&pencil.k_val).zip(&pencil.m_val) {
                *a = kv - s * mv;
            }
            let a = faer::sparse::SparseColMatRef::new(pencil.pattern.as_ref(), &a_val);
            let res = sym.factorize_numeric_ldlt(
                &mut values,
                a,
                Side::Lower,
                LdltRegularization::default(),
                par,
                MemStack::new(&mut mem),
                Default::default(),
            );
            match res {
                Ok(_) => {
                    let negative = count_negative(sym, &values);
                    return Ok(Self {
                        pencil,
                        values,
                        a_val,
                        sigma: s,
                        negative,
                    });
                }
                Err(LdltError::ZeroPivot { .. }) => {
                    let rel = 1e-8 * 10f64.powi(attempt as i32);
                    s = sigma + rel * sigma.abs().max(pencil.scale);
                }
            }
        }
        pencil.give_back(values, a_val);
        Err(ModalError::ZeroPivot {
            sigma: s,
            attempts: MAX_PERTURBATIONS + 1,
        })
    }

    /// Shift actually factored (rad²/s²).
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// Number of negative pivots of $D$ = number of eigenvalues $\omega^2 < \sigma$.
    pub fn negative_pivots(&self) -> usize {
        self.negative
    }

    /// Solves $(K - \sigma M) X = B$ in place for all columns of `rhs` at once.
    pub fn solve_in_place(&self, rhs: MatMut<'_, f64>) -> Result<(), ModalError> {
        if rhs.nrows() != self.pencil.n() {
            return Err(ModalError::Dimension {
                what: "right-hand side rows",
                expected: self.pencil.n(),
                got: rhs.nrows(),
            });
        }
        let sym = &self.pencil.symbolic;
        let par = self.pencil.par;
        let mut mem = MemBuffer::try_new(sym.solve_in_place_scratch::<f64>(rhs.ncols(), par))
            .map_err(|_| ModalError::Symbolic("out of memory for solve workspace".into()))?;
        LdltRef::new(sym, &self.values).solve_in_place_with_conj(Conj::No, rhs, par, MemStack::new(&mut mem));
        Ok(())
    }
}

impl Drop for ShiftedFactor<'_> {
    fn drop(&mut self) {
        self.pencil
            .give_back(std::mem::take(&mut self.values), std::mem::take(&mut self.a_val));
    }
}

/// Counts the negative entries of $D$ in faer's $LDL^\top$ storage.
fn count_negative(sym: &SymbolicCholesky<usize>, values: &[f64]) -> usize {
    match sym.raw() {
        SymbolicCholeskyRaw::Simplicial(s) => {
            let l = simplicial::SimplicialLdltRef::new(s, values);
            let cp = s.col_ptr();
            let vals = l.values();
            (0..s.nrows()).filter(|&j| vals[cp[j]] < 0.0).count()
        }
        SymbolicCholeskyRaw::Supernodal(s) => {
            let l = supernodal::SupernodalLdltRef::new(s, values);
            let mut neg = 0;
            for k in 0..s.n_supernodes() {
                let d = l.supernode(k).val();
                let w = d.ncols();
                neg += (0..w).filter(|&i| d[(i, i)] < 0.0).count();
            }
            neg
        }
    }
}
