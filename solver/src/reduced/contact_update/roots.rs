//! The roots of det(I + G(s)) = 0, $G(s) = \sum_i a_i b_i^T/(s-\lambda_i)$, one near each base pole.
//!
//! Poles whose reach |a_i||b_i| (the largest shift the change can give them to first order) is
//! negligible stay where they are: their row or column of the change vanishes. The others are
//! grouped: two poles whose mutual coupling $\sqrt{|b_i^T a_j||b_j^T a_i|}$ reaches
//! [`COUPLING`] times their distance (at the base, or after their first-order shifts) are solved
//! together. For a group S with the rest R, the determinant lemma turns the condition into the
//! small nonlinear eigenproblem
//!
//! $s \in \operatorname{eig}\big(\Lambda_S - B_S^T (I + G_R(s))^{-1} A_S\big)$,
//!
//! (for one pole: $s = \lambda_i - b_i^T(I + G_R(s))^{-1}a_i$), solved from s = λ by successive
//! linear problems (Newton's method for one pole) or, in a large group, Ehrlich–Aberth steps
//! ([`group_roots`]): $G_R$ is smooth near the group, since the poles it holds are far from it
//! relative to their coupling. One sweep evaluates $G_R$ and $G_R'$ at every moving root in two
//! real matrix products over the conjugate pairs of poles ([`super::resolvent`]). A group whose
//! mirror image is another group is solved once and its roots conjugated.

use super::local::LocalSums;
use super::resolvent::{PoleSums, Sums};
use super::UpdateStats;
use crate::reduced::ReducedError;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{evd_cplx, evd_scratch, ComputeEigenvectors};
use faer::{c64, Accum, Mat, MatRef, Par};
use rayon::prelude::*;

/// Poles are grouped when their coupling reaches this share of their distance.
const COUPLING: f64 = 0.3;
/// A pole whose reach is below this share of max(|λ|, 1 rad/s) does not move.
const DEFLATE: f64 = 1e-14;
/// Relative change (of max(|s|, 1 rad/s)) below which a root has converged …
const TOL: f64 = 1e-12;
/// … or at which it has when the next change that quadratic convergence predicts is below this …
const PREDICTED_TOL: f64 = 1e-14;
/// … or below which it has when it no longer shrinks: near a coalescence (a defective pair) the
/// roots are determined to about the square root of the rounding error only.
const STAGNATION_TOL: f64 = 1e-7;
const MAX_SWEEPS: usize = 40;
/// Rows of the secular function evaluated per parallel task, and groups stepped per task.
const PARALLEL_ROWS: usize = 128;
const PARALLEL_GROUPS: usize = 64;
/// Largest group solved by linearized pencils (O(k³) per root); larger ones take Aberth steps
/// (O(k c²) per root).
const PENCIL_MAX: usize = 24;

/// Whether a group of `k` poles has a row at its centre.
fn uses_centre(k: usize) -> bool {
    k > 1 && k <= PENCIL_MAX
}

/// One group being solved: its poles and current roots.
struct Group {
    poles: Vec<usize>,
    roots: Vec<c64>,
    done: bool,
    /// Relative change of the last sweep.
    change: f64,
}

/// All roots (one per pole, in no particular order) and what the solve did. `local`: the base's
/// expansions combined for this change, which serve the points near their poles. `start`: the
/// roots of a nearby change of the same base, from which each group whose poles they cover one
/// to one starts (the others start from their poles).
pub fn solve(
    lambda: &[c64],
    partner: &[usize],
    a: &Mat<c64>,
    b: &Mat<c64>,
    local: Option<&LocalSums<'_>>,
    start: Option<&[Root]>,
) -> Result<(Roots, UpdateStats), ReducedError> {
    let np = lambda.len();
    let nc = a.ncols();
    let norm = |m: &Mat<c64>, i: usize| (0..nc).map(|c| m[(i, c)].norm_sqr()).sum::<f64>().sqrt();
    let reach: Vec<f64> = (0..np).map(|i| norm(a, i) * norm(b, i)).collect();
    let active: Vec<usize> = (0..np)
        .filter(|&i| reach[i] > DEFLATE * lambda[i].norm().max(1.0))
        .collect();
    let mut stats = UpdateStats {
        active: active.len(),
        ..UpdateStats::default()
    };
    let mut values: Vec<Root> = (0..np)
        .filter(|&i| reach[i] <= DEFLATE * lambda[i].norm().max(1.0))
        .map(|i| Root {
            value: lambda[i],
            pole: i,
            group: None,
        })
        .collect();
    let mut solved_groups: Vec<Vec<usize>> = Vec::new();
    if active.is_empty() {
        return Ok((
            Roots {
                roots: values,
                groups: solved_groups,
            },
            stats,
        ));
    }
    let dot = |i: usize, j: usize| (0..nc).map(|c| b[(i, c)] * a[(j, c)]).sum::<c64>();
    let group_of = groups(lambda, &active, &reach, &dot);
    let (mut solved, mirrored) = split_mirrors(&group_of, &active, partner)?;
    let mut near: Vec<Vec<c64>> = vec![Vec::new(); if start.is_some() { np } else { 0 }];
    for r in start.unwrap_or(&[]) {
        if let Some(v) = near.get_mut(r.pole) {
            v.push(r.value);
        }
    }
    for g in &mut solved {
        let warm: Vec<c64> = g
            .poles
            .iter()
            .flat_map(|&i| near.get(i).into_iter().flatten().copied())
            .collect();
        g.roots = if warm.len() == g.poles.len() {
            warm
        } else {
            g.poles.iter().map(|&i| lambda[i]).collect()
        };
    }
    stats.clusters = group_of.iter().max().map_or(0, |m| m + 1);
    stats.largest_cluster = solved.iter().map(|g| g.poles.len()).max().unwrap_or(0);
    let mut sums = PoleSums::new(&active, lambda, partner, a, b);
    for sweep in 1..=MAX_SWEEPS {
        stats.sweeps = sweep;
        // Rows: each root of an unfinished group, and the centre of a group solved by pencils.
        let mut rows: Vec<(usize, c64)> = Vec::new();
        for (gi, g) in solved.iter().enumerate().filter(|(_, g)| !g.done) {
            rows.extend(g.roots.iter().map(|&s| (gi, s)));
            if uses_centre(g.poles.len()) {
                rows.push((gi, g.roots.iter().sum::<c64>() / g.roots.len() as f64));
            }
        }
        if rows.is_empty() {
            break;
        }
        let width = nc * nc;
        let (g0, g1) = secular_sums(lambda, &rows, &solved, &mut sums, local, &mut stats, width);
        // Each unfinished group's first row, then the groups' steps in parallel.
        let mut first = vec![usize::MAX; solved.len()];
        let mut r = 0;
        for (gi, g) in solved.iter().enumerate().filter(|(_, g)| !g.done) {
            first[gi] = r;
            r += g.poles.len() + usize::from(uses_centre(g.poles.len()));
        }
        solved
            .par_iter_mut()
            .zip(first.par_iter())
            .with_min_len(PARALLEL_GROUPS)
            .filter(|(g, _)| !g.done)
            .try_for_each(|(g, &r)| -> Result<(), ReducedError> {
                let rows_of = g.poles.len() + usize::from(uses_centre(g.poles.len()));
                let at: Vec<Expansion> = (r..r + rows_of)
                    .map(|row| Expansion {
                        s: rows[row].1,
                        g0: &g0[row * width..(row + 1) * width],
                        g1: &g1[row * width..(row + 1) * width],
                    })
                    .collect();
                let new = group_roots(g, &at, lambda, a, b)?;
                let change = g
                    .roots
                    .iter()
                    .zip(&new)
                    .map(|(s, t)| abs(s - t) / abs(*s).max(1.0))
                    .fold(0.0, f64::max);
                g.roots = new;
                // Newton's method converges quadratically: from this change and the last, the
                // next would be about change³/last², which, far below TOL, is the error left.
                let predicted = if g.change.is_finite() && change < g.change {
                    change.powi(3) / (g.change * g.change)
                } else {
                    f64::INFINITY
                };
                g.done = change <= TOL
                    || predicted <= PREDICTED_TOL
                    || (change <= STAGNATION_TOL && change > 0.5 * g.change);
                g.change = change;
                Ok(())
            })?;
        if solved.iter().all(|g| g.done) {
            break;
        }
    }
    if let Some(g) = solved.iter().find(|g| !g.done) {
        return Err(ReducedError::Eigen(format!(
            "contact update: the roots near {:.6e} did not converge in {MAX_SWEEPS} sweeps",
            lambda[g.poles[0]]
        )));
    }
    for (g, mirror) in solved.iter().zip(&mirrored) {
        let own = solved_groups.len();
        solved_groups.push(g.poles.clone());
        if *mirror {
            solved_groups.push(g.poles.iter().map(|&i| partner[i]).collect());
        }
        for &s in &g.roots {
            let pole = g
                .poles
                .iter()
                .copied()
                .min_by(|&p, &q| abs(s - lambda[p]).total_cmp(&abs(s - lambda[q])))
                .unwrap_or(g.poles[0]);
            values.push(Root {
                value: s,
                pole,
                group: Some(own),
            });
            if *mirror {
                values.push(Root {
                    value: s.conj(),
                    pole: partner[pole],
                    group: Some(own + 1),
                });
            }
        }
    }
    Ok((
        Roots {
            roots: values,
            groups: solved_groups,
        },
        stats,
    ))
}

/// One root of the changed problem: the base pole it was found from (the nearest of its group)
/// and its group (an index into [`Roots::groups`]); no group for a pole the change does not
/// reach (the root is the pole).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Root {
    pub value: c64,
    pub pole: usize,
    pub group: Option<usize>,
}

/// All roots, and the pole groups that were solved together.
pub struct Roots {
    pub roots: Vec<Root>,
    pub groups: Vec<Vec<usize>>,
}

/// $G_R$, $G_R'$ (rows of c² entries, row-major) at each row's point, leaving out the row's group:
/// from the local expansions where they serve, from the sums over all pairs for the rest.
fn secular_sums(
    lambda: &[c64],
    rows: &[(usize, c64)],
    solved: &[Group],
    sums: &mut PoleSums,
    local: Option<&LocalSums<'_>>,
    stats: &mut UpdateStats,
    width: usize,
) -> (Vec<c64>, Vec<c64>) {
    let zero = c64::new(0.0, 0.0);
    let (mut g0, mut g1) = (vec![zero; rows.len() * width], vec![zero; rows.len() * width]);
    // The rows are independent: evaluated in parallel (a few µs each, thousands per sweep).
    let served: Vec<bool> = g0
        .par_chunks_mut(width)
        .zip(g1.par_chunks_mut(width))
        .zip(rows.par_iter())
        .with_min_len(PARALLEL_ROWS)
        .map(|((to0, to1), &(gi, s))| {
            local.is_some_and(|l| l.evaluate(lambda, s, &solved[gi].poles, to0, to1))
        })
        .collect();
    let rest: Vec<usize> = (0..rows.len()).filter(|&r| !served[r]).collect();
    stats.local_rows += rows.len() - rest.len();
    stats.full_rows += rest.len();
    if !rest.is_empty() {
        let points: Vec<c64> = rest.iter().map(|&r| rows[r].1).collect();
        let Sums { g0: h0, g1: h1 } = sums.evaluate(lambda, &points, |q| &solved[rows[rest[q]].0].poles);
        for (q, &r) in rest.iter().enumerate() {
            for pq in 0..width {
                g0[r * width + pq] = h0[(q, pq)];
                g1[r * width + pq] = h1[(q, pq)];
            }
        }
    }
    (g0, g1)
}

/// Group index of each active pole (by position in `active`), by union of coupled pairs.
fn groups(lambda: &[c64], active: &[usize], reach: &[f64], dot: &dyn Fn(usize, usize) -> c64) -> Vec<usize> {
    let n = active.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&p, &q| lambda[active[p]].im.total_cmp(&lambda[active[q]].im));
    let wmax = active.iter().map(|&i| reach[i]).fold(0.0, f64::max);
    let root_reach: Vec<f64> = reach.iter().map(|w| w.sqrt() / COUPLING).collect();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    for (pos, &p) in order.iter().enumerate() {
        let i = active[p];
        // A coupled pair is closer than √(w_i w_j)/COUPLING + w_i + w_j (module docs).
        let radius = (reach[i] * wmax).sqrt() / COUPLING + reach[i] + wmax;
        let shifted_i = lambda[i] - dot(i, i);
        for &q in &order[pos + 1..] {
            let j = active[q];
            let gap = lambda[j].im - lambda[i].im;
            if gap > radius {
                break;
            }
            // The same bound with the pair's own reaches: most pairs end here, without products.
            if root_reach[i] * root_reach[j] * COUPLING + reach[i] + reach[j] < gap {
                continue;
            }
            let d0 = (lambda[i] - lambda[j]).norm_sqr();
            let d1 = (shifted_i - lambda[j] + dot(j, j)).norm_sqr();
            if (dot(i, j).norm_sqr() * dot(j, i).norm_sqr()).sqrt() >= COUPLING * COUPLING * d0.min(d1) {
                let (ri, rj) = (find(&mut parent, p), find(&mut parent, q));
                parent[ri] = rj;
            }
        }
    }
    let mut id = vec![usize::MAX; n];
    let mut next = 0;
    (0..n)
        .map(|p| {
            let root = find(&mut parent, p);
            if id[root] == usize::MAX {
                id[root] = next;
                next += 1;
            }
            id[root]
        })
        .collect()
}

/// The groups to solve, each with whether its mirror image (the group of the conjugate poles,
/// another group) takes the conjugate roots.
fn split_mirrors(
    group_of: &[usize],
    active: &[usize],
    partner: &[usize],
) -> Result<(Vec<Group>, Vec<bool>), ReducedError> {
    let count = group_of.iter().max().map_or(0, |m| m + 1);
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); count];
    let mut position = std::collections::HashMap::new();
    for (p, &i) in active.iter().enumerate() {
        members[group_of[p]].push(i);
        position.insert(i, p);
    }
    let (mut solved, mut mirrored) = (Vec::new(), Vec::new());
    for (gi, poles) in members.into_iter().enumerate() {
        let mirror_of = |i: &usize| position.get(&partner[*i]).map(|&p| group_of[p]);
        let mirror = mirror_of(&poles[0]);
        if poles.iter().any(|i| mirror_of(i) != mirror) {
            return Err(ReducedError::Eigen(
                "contact update: the pole groups are not symmetric under conjugation".into(),
            ));
        }
        let Some(mirror) = mirror else {
            return Err(ReducedError::Eigen(
                "contact update: a pole has no conjugate".into(),
            ));
        };
        if mirror < gi {
            continue;
        }
        solved.push(Group {
            roots: Vec::new(),
            poles,
            done: false,
            change: f64::INFINITY,
        });
        mirrored.push(mirror != gi);
    }
    Ok((solved, mirrored))
}

/// $G_R$ and $G_R'$ (rows of c² entries) at one point s.
struct Expansion<'a> {
    s: c64,
    g0: &'a [c64],
    g1: &'a [c64],
}

/// New roots of group `g` from $G_R$, $G_R'$ at each current root (and, for a group of two to
/// [`PENCIL_MAX`] poles, at its centre: the last entry). Up to that size by successive linear
/// problems: each root takes an eigenvalue of T linearized at it,
/// $T(\sigma) \approx T(s) + (\sigma - s)T'(s)$ (for one pole, Newton's method on s − T(s)), the
/// one nearest the eigenvalue assigned to it one to one at the centre; fast also for the nearly
/// repeated roots of identical wheels. Larger groups: [`aberth`].
fn group_roots(
    g: &Group,
    at: &[Expansion<'_>],
    lambda: &[c64],
    a: &Mat<c64>,
    b: &Mat<c64>,
) -> Result<Vec<c64>, ReducedError> {
    let k = g.poles.len();
    let nc = a.ncols();
    let (zero, one) = (c64::new(0.0, 0.0), c64::new(1.0, 0.0));
    let a_s = Mat::<c64>::from_fn(nc, k, |c, l| a[(g.poles[l], c)]);
    // sI − T and I − T' at e.s, with T = Λ_S − B_Sᵀ(I + G)⁻¹A_S and T' = B_Sᵀ(I + G)⁻¹G'(I + G)⁻¹A_S.
    let expand = |e: &Expansion<'_>| -> Result<(Mat<c64>, Mat<c64>), ReducedError> {
        let ig = Mat::<c64>::from_fn(nc, nc, |p, q| e.g0[p * nc + q] + if p == q { one } else { zero });
        let g1 = Mat::<c64>::from_fn(nc, nc, |p, q| e.g1[p * nc + q]);
        let z = solve_small(ig.as_ref(), a_s.as_ref())?;
        let y = solve_small(ig.as_ref(), product(g1.as_ref(), z.as_ref()).as_ref())?;
        let bt =
            |m: &Mat<c64>, p: usize, l: usize| (0..nc).map(|c| b[(g.poles[p], c)] * m[(c, l)]).sum::<c64>();
        let shifted = Mat::<c64>::from_fn(
            k,
            k,
            |p, l| if p == l { e.s - lambda[g.poles[p]] } else { zero } + bt(&z, p, l),
        );
        let slope = Mat::<c64>::from_fn(k, k, |p, l| if p == l { one } else { zero } - bt(&y, p, l));
        Ok((shifted, slope))
    };
    // σ with (sI − T)v = (s − σ)(I − T')v: the eigenvalues s − eig((I − T')⁻¹(sI − T)).
    let pencil = |e: &Expansion<'_>| -> Result<Vec<c64>, ReducedError> {
        let (shifted, slope) = expand(e)?;
        let m = solve_small(slope.as_ref(), shifted.as_ref())?;
        Ok(eigenvalues(m.as_ref())?.into_iter().map(|mu| e.s - mu).collect())
    };
    if k == 1 {
        if let Some(root) = newton_single(&at[0], g.poles[0], lambda, a, b) {
            return root.map(|s| vec![s]);
        }
        return Ok(vec![pencil(&at[0])?[0]]);
    }
    if k > PENCIL_MAX {
        return Ok(aberth(g, at, lambda, a, b));
    }
    // Assign the roots one to one to the eigenvalues of the pencil at the centre (the last
    // entry), nearest pairs first; each root then takes the eigenvalue of its own pencil nearest
    // its assigned one.
    let centre = pencil(&at[k])?;
    let mut pairs: Vec<(f64, usize, usize)> = Vec::with_capacity(k * k);
    for (r, s) in g.roots.iter().enumerate() {
        for (e, t) in centre.iter().enumerate() {
            pairs.push(((s - t).norm(), r, e));
        }
    }
    pairs.sort_by(|x, y| x.0.total_cmp(&y.0));
    let (mut target, mut taken) = (vec![None; k], vec![false; k]);
    for (_, r, e) in pairs {
        if target[r].is_none() && !taken[e] {
            target[r] = Some(centre[e]);
            taken[e] = true;
        }
    }
    (0..k)
        .map(|r| {
            // From the poles (the first sweep) the assignment at the centre; then the root
            // itself, whose own pencil has an eigenvalue at it at the fixed point.
            let t = if g.change.is_infinite() {
                target[r].unwrap_or(g.roots[r])
            } else {
                g.roots[r]
            };
            Ok(pencil(&at[r])?
                .into_iter()
                .min_by(|x, y| (x - t).norm().total_cmp(&(y - t).norm()))
                .unwrap_or(t))
        })
        .collect()
}

/// Contacts up to which [`newton_single`] works in fixed-size arrays.
const STACK_CONTACTS: usize = 8;

/// The Newton step of a group of one pole i, $\sigma = s - (s - T(s))/(1 - T'(s))$ (the pencil
/// of [`group_roots`] for k = 1), without allocating: most groups are single poles. `None` when
/// there are more contacts than [`STACK_CONTACTS`].
fn newton_single(
    e: &Expansion<'_>,
    i: usize,
    lambda: &[c64],
    a: &Mat<c64>,
    b: &Mat<c64>,
) -> Option<Result<c64, ReducedError>> {
    let nc = a.ncols();
    if nc > STACK_CONTACTS {
        return None;
    }
    let zero = c64::new(0.0, 0.0);
    let mut lu = [zero; STACK_CONTACTS * STACK_CONTACTS];
    for p in 0..nc {
        for q in 0..nc {
            lu[p * nc + q] = e.g0[p * nc + q] + if p == q { c64::new(1.0, 0.0) } else { zero };
        }
    }
    let mut pivots = [0usize; STACK_CONTACTS];
    for col in 0..nc {
        let piv = (col..nc)
            .max_by(|&p, &q| {
                lu[p * nc + col]
                    .norm_sqr()
                    .total_cmp(&lu[q * nc + col].norm_sqr())
            })
            .unwrap_or(col);
        let pivot = lu[piv * nc + col].norm_sqr();
        if pivot.is_nan() || pivot == 0.0 {
            return Some(Err(ReducedError::Eigen(
                "contact update: singular coupling matrix".into(),
            )));
        }
        pivots[col] = piv;
        for j in 0..nc {
            lu.swap(col * nc + j, piv * nc + j);
        }
        let inv = lu[col * nc + col].inv();
        for row in col + 1..nc {
            let f = lu[row * nc + col] * inv;
            lu[row * nc + col] = f;
            for j in col + 1..nc {
                let v = lu[col * nc + j];
                lu[row * nc + j] -= f * v;
            }
        }
    }
    let solve = |x: &mut [c64; STACK_CONTACTS]| {
        // The row exchanges of the factorization moved the multipliers with them: all first.
        for (col, &piv) in pivots.iter().enumerate().take(nc) {
            x.swap(col, piv);
        }
        for col in 0..nc {
            for row in col + 1..nc {
                let v = x[col];
                x[row] -= lu[row * nc + col] * v;
            }
        }
        for col in (0..nc).rev() {
            let mut v = x[col];
            for j in col + 1..nc {
                v -= lu[col * nc + j] * x[j];
            }
            x[col] = v / lu[col * nc + col];
        }
    };
    // z = (I + G)⁻¹a_i, y = (I + G)⁻¹G'z; T = λ_i − bᵀz, T' = bᵀy.
    let mut z = [zero; STACK_CONTACTS];
    (0..nc).for_each(|c| z[c] = a[(i, c)]);
    solve(&mut z);
    let mut y = [zero; STACK_CONTACTS];
    for (p, yp) in y.iter_mut().enumerate().take(nc) {
        *yp = (0..nc).map(|q| e.g1[p * nc + q] * z[q]).sum();
    }
    solve(&mut y);
    let shifted = e.s - lambda[i] + (0..nc).map(|c| b[(i, c)] * z[c]).sum::<c64>();
    let slope = c64::new(1.0, 0.0) - (0..nc).map(|c| b[(i, c)] * y[c]).sum::<c64>();
    let root = e.s - shifted / slope;
    Some(if root.re.is_finite() && root.im.is_finite() {
        Ok(root)
    } else {
        Err(ReducedError::Eigen(
            "contact update: non-finite coupling solve".into(),
        ))
    })
}

/// One Ehrlich–Aberth step for every root of a large group on
/// $\varphi(s) = \det(sI - T(s)) = \prod_{j \in S}(s - \lambda_j)\,\det(I + G(s))/\det(I + G_R(s))$,
/// whose zeros near the group are its roots:
/// $\varphi'/\varphi = \sum_S 1/(s - \lambda_j) + \mathrm{tr}((I + G)^{-1}G') - \mathrm{tr}((I + G_R)^{-1}G_R')$,
/// c × c work per root; the repulsion of the group's other roots keeps the roots apart. A root
/// where a matrix is singular (an exact root) stays.
fn aberth(g: &Group, at: &[Expansion<'_>], lambda: &[c64], a: &Mat<c64>, b: &Mat<c64>) -> Vec<c64> {
    let nc = a.ncols();
    let (zero, one) = (c64::new(0.0, 0.0), c64::new(1.0, 0.0));
    let log_derivative = |e: &Expansion<'_>| -> Option<c64> {
        let mut full = Mat::<c64>::from_fn(nc, nc, |p, q| e.g0[p * nc + q] + if p == q { one } else { zero });
        let rest = full.clone();
        let mut slope = Mat::<c64>::from_fn(nc, nc, |p, q| e.g1[p * nc + q]);
        let rest_slope = slope.clone();
        let mut poles = zero;
        for &j in &g.poles {
            let inv = (e.s - lambda[j]).inv();
            poles += inv;
            for p in 0..nc {
                for q in 0..nc {
                    let t = a[(j, p)] * b[(j, q)] * inv;
                    full[(p, q)] += t;
                    slope[(p, q)] -= t * inv;
                }
            }
        }
        let tr = |m: &Mat<c64>, d: &Mat<c64>| {
            solve_small(m.as_ref(), d.as_ref())
                .ok()
                .map(|x| (0..nc).map(|i| x[(i, i)]).sum::<c64>())
        };
        Some(poles + tr(&full, &slope)? - tr(&rest, &rest_slope)?)
    };
    let k = g.poles.len();
    (0..k)
        .map(|r| {
            let s = g.roots[r];
            let Some(q) = log_derivative(&at[r]) else { return s };
            let repulsion: c64 = (0..k).filter(|&j| j != r).map(|j| (s - g.roots[j]).inv()).sum();
            let step = (q - repulsion).inv();
            if step.re.is_finite() && step.im.is_finite() {
                s - step
            } else {
                s
            }
        })
        .collect()
}

/// Eigenvalues of a small complex matrix.
fn eigenvalues(m: MatRef<'_, c64>) -> Result<Vec<c64>, ReducedError> {
    let n = m.nrows();
    if n == 1 {
        return Ok(vec![m[(0, 0)]]);
    }
    let mut s = faer::diag::Diag::<c64>::zeros(n);
    let no = ComputeEigenvectors::No;
    let params = Default::default();
    let scratch = evd_scratch::<c64>(n, no, no, Par::Seq, params);
    let mut buf = MemBuffer::try_new(scratch)
        .map_err(|_| ReducedError::Eigen("contact update: out of memory".into()))?;
    evd_cplx(
        m,
        s.as_mut(),
        None,
        None,
        Par::Seq,
        MemStack::new(&mut buf),
        params,
    )
    .map_err(|e| ReducedError::Eigen(format!("contact update: {e:?}")))?;
    Ok((0..n).map(|i| s[i]).collect())
}

/// X with A X = B for a small square A (Gaussian elimination with partial pivoting).
pub fn solve_small(a: MatRef<'_, c64>, rhs: MatRef<'_, c64>) -> Result<Mat<c64>, ReducedError> {
    let n = a.nrows();
    let mut m = a.to_owned();
    let mut x = rhs.to_owned();
    for col in 0..n {
        let piv = (col..n)
            .max_by(|&p, &q| m[(p, col)].norm_sqr().total_cmp(&m[(q, col)].norm_sqr()))
            .unwrap_or(col);
        let pivot = m[(piv, col)].norm_sqr();
        if pivot.is_nan() || pivot == 0.0 {
            return Err(ReducedError::Eigen(
                "contact update: singular coupling matrix".into(),
            ));
        }
        for j in 0..n {
            let t = m[(col, j)];
            m[(col, j)] = m[(piv, j)];
            m[(piv, j)] = t;
        }
        for j in 0..x.ncols() {
            let t = x[(col, j)];
            x[(col, j)] = x[(piv, j)];
            x[(piv, j)] = t;
        }
        let inv = m[(col, col)].inv();
        for row in col + 1..n {
            let f = m[(row, col)] * inv;
            if f.re == 0.0 && f.im == 0.0 {
                continue;
            }
            for j in col..n {
                let v = m[(col, j)];
                m[(row, j)] -= f * v;
            }
            for j in 0..x.ncols() {
                let v = x[(col, j)];
                x[(row, j)] -= f * v;
            }
        }
    }
    for col in (0..n).rev() {
        let inv = m[(col, col)].inv();
        for j in 0..x.ncols() {
            let mut v = x[(col, j)];
            for k in col + 1..n {
                v -= m[(col, k)] * x[(k, j)];
            }
            x[(col, j)] = v * inv;
        }
    }
    if x.col_iter()
        .any(|c| c.iter().any(|v| !v.re.is_finite() || !v.im.is_finite()))
    {
        return Err(ReducedError::Eigen(
            "contact update: non-finite coupling solve".into(),
        ));
    }
    Ok(x)
}

/// A B on this thread.
/// The product of two complex matrices.
pub(super) fn product(a: MatRef<'_, c64>, b: MatRef<'_, c64>) -> Mat<c64> {
    let mut out = Mat::<c64>::zeros(a.nrows(), b.ncols());
    faer::linalg::matmul::matmul(out.as_mut(), Accum::Replace, a, b, c64::new(1.0, 0.0), Par::Seq);
    out
}

/// |z| without the overflow guards of `hypot` (the values here are far from the range's limits).
fn abs(z: c64) -> f64 {
    z.norm_sqr().sqrt()
}

/// Inverse of a small square matrix.
pub fn inverse(a: MatRef<'_, c64>) -> Result<Mat<c64>, ReducedError> {
    solve_small(a, Mat::<c64>::identity(a.nrows(), a.nrows()).as_ref())
}
