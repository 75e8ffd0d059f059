//! Symbolic sparsity pattern of node-coupled 3-DOF matrices and parallel assembly of element
//! matrices into it.
//!
//! DOF `3i + c` is component c (0 = x, 1 = y, 2 = z) of node i. Two nodes are neighbours when they
//! share an element or a spring. The *block* pattern stores, for every neighbour pair, the full
//! 3 × 3 block (stiffness, damping); the *diagonal* pattern only its diagonal (the consistent mass,
//! $M = m \otimes I_3$). Columns of node j are contiguous, so assembly runs in parallel over nodes,
//! each thread owning the columns of its nodes.

use crate::system::Csc;
use faer::sparse::SymbolicSparseColMat;
use nalgebra::SMatrix;
use rayon::prelude::*;

/// Node adjacency: sorted neighbours (including the node itself) and node → (element, local index).
pub struct NodeGraph {
    pub nbr_ptr: Vec<usize>,
    pub nbr: Vec<u32>,
    pub elem_ptr: Vec<usize>,
    pub elem: Vec<(u32, u8)>,
}

impl NodeGraph {
    /// Graph of `n` nodes coupled by the hexahedra and by the extra node pairs (springs, contacts).
    pub fn new(n: usize, hexes: &[[usize; 8]], pairs: &[(usize, usize)]) -> NodeGraph {
        let mut elem_ptr = vec![0usize; n + 1];
        for h in hexes {
            for &a in h {
                elem_ptr[a + 1] += 1;
            }
        }
        for i in 0..n {
            elem_ptr[i + 1] += elem_ptr[i];
        }
        let mut fill = elem_ptr.clone();
        let mut elem = vec![(0u32, 0u8); elem_ptr[n]];
        for (e, h) in hexes.iter().enumerate() {
            for (l, &a) in h.iter().enumerate() {
                elem[fill[a]] = (e as u32, l as u8);
                fill[a] += 1;
            }
        }
        let mut extra: Vec<Vec<u32>> = vec![Vec::new(); n];
        for &(a, b) in pairs {
            extra[a].push(b as u32);
            extra[b].push(a as u32);
        }
        let lists: Vec<Vec<u32>> = (0..n)
            .into_par_iter()
            .map(|j| {
                let mut v: Vec<u32> = vec![j as u32];
                for &(e, _) in &elem[elem_ptr[j]..elem_ptr[j + 1]] {
                    v.extend(hexes[e as usize].iter().map(|&a| a as u32));
                }
                v.extend_from_slice(&extra[j]);
                v.sort_unstable();
                v.dedup();
                v
            })
            .collect();
        let mut nbr_ptr = Vec::with_capacity(n + 1);
        nbr_ptr.push(0);
        for l in &lists {
            nbr_ptr.push(nbr_ptr.last().copied().unwrap_or(0) + l.len());
        }
        let nbr = lists.concat();
        NodeGraph {
            nbr_ptr,
            nbr,
            elem_ptr,
            elem,
        }
    }

    fn nbrs(&self, j: usize) -> &[u32] {
        &self.nbr[self.nbr_ptr[j]..self.nbr_ptr[j + 1]]
    }

    /// CSC structure: `block` = full 3 × 3 blocks, otherwise diagonal of each block.
    pub fn symbolic(&self, block: bool) -> SymbolicSparseColMat<usize> {
        let n = self.nbr_ptr.len() - 1;
        let per = if block { 3 } else { 1 };
        let mut col_ptr = Vec::with_capacity(3 * n + 1);
        let mut row_idx = Vec::with_capacity(3 * per * self.nbr.len());
        col_ptr.push(0);
        for j in 0..n {
            for c in 0..3 {
                for &i in self.nbrs(j) {
                    if block {
                        row_idx.extend([3 * i as usize, 3 * i as usize + 1, 3 * i as usize + 2]);
                    } else {
                        row_idx.push(3 * i as usize + c);
                    }
                }
                col_ptr.push(row_idx.len());
            }
        }
        SymbolicSparseColMat::new_checked(3 * n, 3 * n, col_ptr, None, row_idx)
    }

    fn split<'a>(&self, values: &'a mut [f64], per: usize) -> Vec<&'a mut [f64]> {
        let n = self.nbr_ptr.len() - 1;
        let mut out = Vec::with_capacity(n);
        let mut rest = values;
        for j in 0..n {
            let len = 3 * per * self.nbrs(j).len();
            let (head, tail) = rest.split_at_mut(len);
            out.push(head);
            rest = tail;
        }
        out
    }

    /// Assembles element stiffness-type matrices (element e uses `classes[class[e]]`) into the
    /// block pattern; returns the values in CSC order.
    pub fn assemble_block(
        &self,
        hexes: &[[usize; 8]],
        class: &[u32],
        classes: &[SMatrix<f64, 24, 24>],
    ) -> Vec<f64> {
        let mut values = vec![0.0; 9 * self.nbr.len()];
        let chunks = self.split(&mut values, 3);
        chunks.into_par_iter().enumerate().for_each(|(j, out)| {
            let nb = self.nbrs(j);
            let stride = 3 * nb.len();
            for &(e, b) in &self.elem[self.elem_ptr[j]..self.elem_ptr[j + 1]] {
                let k = &classes[class[e as usize] as usize];
                let b = b as usize;
                for (a, &i) in hexes[e as usize].iter().enumerate() {
                    let p = nb.binary_search(&(i as u32)).unwrap_or(0);
                    for c in 0..3 {
                        for r in 0..3 {
                            out[c * stride + 3 * p + r] += k[(3 * a + r, 3 * b + c)];
                        }
                    }
                }
            }
        });
        values
    }

    /// Assembles scalar element matrices ⊗ I₃ (consistent mass) into the diagonal pattern.
    pub fn assemble_diagonal(
        &self,
        hexes: &[[usize; 8]],
        class: &[u32],
        classes: &[SMatrix<f64, 8, 8>],
    ) -> Vec<f64> {
        let mut values = vec![0.0; 3 * self.nbr.len()];
        let chunks = self.split(&mut values, 1);
        chunks.into_par_iter().enumerate().for_each(|(j, out)| {
            let nb = self.nbrs(j);
            let stride = nb.len();
            for &(e, b) in &self.elem[self.elem_ptr[j]..self.elem_ptr[j + 1]] {
                let m = &classes[class[e as usize] as usize];
                for (a, &i) in hexes[e as usize].iter().enumerate() {
                    let p = nb.binary_search(&(i as u32)).unwrap_or(0);
                    for c in 0..3 {
                        out[c * stride + p] += m[(a, b as usize)];
                    }
                }
            }
        });
        values
    }
}

/// A CSC matrix from a symbolic pattern and its values.
pub fn csc(symbolic: SymbolicSparseColMat<usize>, values: Vec<f64>) -> Csc {
    Csc::new(symbolic, values)
}
