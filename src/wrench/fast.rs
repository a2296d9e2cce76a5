//! The fast path: Phi's support function as a sum of per-block dense simplex optima (the torque
//! rows are block-diagonal, Eq. 15, 17), and origin membership as one dense LP over all blocks.

use super::assemble::CoupledBlock;
use super::outcome::{Accuracy, Membership, SolverTrouble, SupportOutcome};
use super::simplex::{self, CapReached, Solved};
use super::verify;
pub(crate) use super::workspace::LpWorkspace;
use super::Global;
use crate::math::{Real, Wrench};

fn cap_trouble(_: CapReached) -> Global {
    Global::Trouble(SolverTrouble::MaxIterations)
}

/// The objective of block `b` for direction `d`: `c_j = -d^T w_j` (the simplex minimizes).
pub(crate) fn objective(b: &CoupledBlock, d: &Wrench, c: &mut Vec<Real>) {
    c.clear();
    c.extend(b.wrench.iter().map(|w| -w.dot(d)));
}

/// Phase 1 of block `b` into `ws.fb`.
pub(crate) fn feasible_basis(b: &CoupledBlock, ws: &mut LpWorkspace) -> Result<(), Global> {
    feasible_basis_for(b, &b.tau, ws)
}

/// Phase 1 of block `b` under the command `tau` (one torque per row of the block). "No
/// solution" is [`Global::Infeasible`] only with a Farkas certificate checked in floating
/// point; a phase 1 whose residual alone says so is [`Global::AlmostInfeasible`] (no verdict).
pub(crate) fn feasible_basis_for(b: &CoupledBlock, tau: &[Real], ws: &mut LpWorkspace) -> Result<(), Global> {
    match phase1_raw(b, tau, ws)? {
        true => Ok(()),
        false if super::farkas::certified_infeasible(&b.torque_map, tau) => Err(Global::Infeasible),
        false => Err(Global::AlmostInfeasible),
    }
}

/// Phase 1 of block `b` under `tau`, uncertified: `Ok(false)` when its residual says the
/// block has no solution.
pub(crate) fn phase1_raw(b: &CoupledBlock, tau: &[Real], ws: &mut LpWorkspace) -> Result<bool, Global> {
    simplex::phase1_into(&b.torque_map, tau, b.cols(), &mut ws.fb, &mut ws.scratch).map_err(cap_trouble)
}

/// The support function in `dirs`, into `out`: per block one phase 1, then one phase 2 per
/// direction from its basis; the per-block optima add up.
pub(crate) fn solve_dirs(
    blocks: &[CoupledBlock],
    offset: &Wrench,
    dirs: &[Wrench],
    ws: &mut LpWorkspace,
    out: &mut Vec<SupportOutcome>,
) -> Result<(), Global> {
    solve_dirs_for(blocks, offset, dirs, None, ws, out)
}

/// [`solve_dirs`] under the command `torques` (per finger block) instead of the blocks' own.
pub(crate) fn solve_dirs_for(
    blocks: &[CoupledBlock],
    offset: &Wrench,
    dirs: &[Wrench],
    torques: Option<&[Vec<Real>]>,
    ws: &mut LpWorkspace,
    out: &mut Vec<SupportOutcome>,
) -> Result<(), Global> {
    // `out` accumulates: Bounded (value, point, scale) per direction until a block is unbounded.
    start(offset, dirs, out);
    for (i, b) in blocks.iter().enumerate() {
        let tau = torques.and_then(|t| t.get(i)).map_or(&b.tau[..], Vec::as_slice);
        add_block(b, tau, dirs, ws, out)?;
    }
    Ok(())
}

/// The start of every accumulation: `h(d) = d^T offset` at the point `offset`.
pub(crate) fn start(offset: &Wrench, dirs: &[Wrench], out: &mut Vec<SupportOutcome>) {
    out.clear();
    out.extend(dirs.iter().map(|d| SupportOutcome::Bounded {
        value: d.dot(offset),
        point: *offset,
        scale: d.dot(offset).abs(),
        gap: verify::dot_error(d.as_slice(), offset.as_slice()),
        accuracy: Accuracy::Full,
    }));
}

/// Adds block `b`'s optima under the command `tau` to the accumulated outcomes `out` (one per
/// direction of `dirs`): one phase 1, then one phase 2 per direction still bounded.
pub(crate) fn add_block(
    b: &CoupledBlock,
    tau: &[Real],
    dirs: &[Wrench],
    ws: &mut LpWorkspace,
    out: &mut [SupportOutcome],
) -> Result<(), Global> {
    feasible_basis_for(b, tau, ws)?;
    let n = ws.fb.cols();
    for (d, o) in dirs.iter().zip(out.iter_mut()) {
        if matches!(o, SupportOutcome::Unbounded { .. }) {
            continue;
        }
        objective(b, d, &mut ws.c);
        match ws.fb.solve(&ws.c, &mut ws.scratch) {
            Solved::Optimal(v) => {
                let proof = prove_optimum(&b.torque_map, tau, n, &ws.c, &ws.scratch, v, &mut ws.verify);
                if let SupportOutcome::Bounded {
                    value,
                    point,
                    scale,
                    gap,
                    accuracy,
                } = o
                {
                    match proof {
                        Ok(g) => *gap = verify::sum_up(*gap, g + verify::add_error(*value - v)),
                        Err(_) => *accuracy = accuracy.min(Accuracy::Unproven),
                    }
                    *value -= v;
                    for (j, x) in ws.scratch.basic(n) {
                        *point += b.wrench[j] * x;
                        *scale += (x * ws.c[j]).abs();
                    }
                }
            }
            Solved::Unbounded(j) => {
                let ray = ws.scratch.ray(n, j).map(|(i, x)| b.wrench[i] * x).sum();
                *o = SupportOutcome::Unbounded {
                    ray,
                    accuracy: ray_accuracy(&b.torque_map, n, &ws.c, &ws.scratch, j, &mut ws.verify),
                };
            }
            Solved::Cap => return Err(Global::Trouble(SolverTrouble::MaxIterations)),
        }
    }
    Ok(())
}

/// `Full` when the unbounded solve in `s` along column `j` is proven a ray of descent
/// (the problem is feasible: a ray of a non-empty set), else `Unproven`.
fn ray_accuracy(
    a: &[Real],
    n: usize,
    c: &[Real],
    s: &simplex::Scratch,
    j: usize,
    v: &mut verify::Scratch,
) -> Accuracy {
    let (mut cols, mut w) = (std::mem::take(&mut v.cols), std::mem::take(&mut v.x));
    cols.clear();
    w.clear();
    for (k, x) in s.entering(n, j) {
        cols.push(k);
        w.push(x);
    }
    let out = match verify::prove_ray(a, n, c, &cols, j, &w, v) {
        Ok(()) => Accuracy::Full,
        Err(_) => Accuracy::Unproven,
    };
    (v.cols, v.x) = (cols, w);
    out
}

/// A proven bound on `|v - p*|` for the optimum `v` of the last solve in `s`.
fn prove_optimum(
    a: &[Real],
    b: &[Real],
    n: usize,
    c: &[Real],
    s: &simplex::Scratch,
    v: Real,
    vs: &mut verify::Scratch,
) -> Result<Real, verify::Unproven> {
    let (mut cols, mut x) = (std::mem::take(&mut vs.cols), std::mem::take(&mut vs.x));
    cols.clear();
    x.clear();
    for (k, xk) in s.basic(n) {
        cols.push(k);
        x.push(xk);
    }
    let out = verify::enclose(a, b, n, c, &cols, &x, vs).map(|e| e.gap_to(v));
    (vs.cols, vs.x) = (cols, x);
    out
}

/// The dense LP over all blocks: their torque rows, plus `sum_c w_c[k] lambda_c = -offset[k]`
/// for every `k` that `pinned` holds, into `ws.dense` and `ws.rhs`; returns the column count.
fn dense_pinned(blocks: &[CoupledBlock], offset: &Wrench, pinned: [bool; 6], ws: &mut LpWorkspace) -> usize {
    let n: usize = blocks.iter().map(CoupledBlock::cols).sum();
    let rows: usize =
        blocks.iter().map(|b| b.tau.len()).sum::<usize>() + pinned.iter().filter(|p| **p).count();
    let LpWorkspace { dense, rhs, .. } = ws;
    dense.clear();
    dense.resize(rows * n, 0.0);
    rhs.clear();
    let (mut row, mut col) = (0, 0);
    for b in blocks {
        let m = b.cols();
        for (i, t) in b.tau.iter().enumerate() {
            dense[row * n + col..row * n + col + m].copy_from_slice(&b.torque_map[i * m..(i + 1) * m]);
            rhs.push(*t);
            row += 1;
        }
        col += m;
    }
    for k in (0..6).filter(|&k| pinned[k]) {
        for (c, w) in blocks.iter().flat_map(|b| &b.wrench).enumerate() {
            dense[row * n + c] = w[k];
        }
        rhs.push(-offset[k]);
        row += 1;
    }
    n
}

/// The support function of the section of Phi where the `pinned` coordinates are zero, in
/// `dirs`, into `out`: one dense phase 1 over all blocks, then one phase 2 per direction.
pub(crate) fn section_dirs(
    blocks: &[CoupledBlock],
    offset: &Wrench,
    pinned: [bool; 6],
    dirs: &[Wrench],
    ws: &mut LpWorkspace,
    out: &mut Vec<SupportOutcome>,
) -> Result<(), Global> {
    let n = dense_pinned(blocks, offset, pinned, ws);
    let LpWorkspace {
        dense,
        rhs,
        fb,
        scratch,
        c,
        verify: vs,
        ..
    } = ws;
    match simplex::phase1_into(dense, rhs, n, fb, scratch) {
        Ok(true) => {}
        // An empty section only with a Farkas certificate, as for a block.
        Ok(false) if super::farkas::certified_infeasible(dense, rhs) => return Err(Global::Infeasible),
        Ok(false) => return Err(Global::AlmostInfeasible),
        Err(cap) => return Err(cap_trouble(cap)),
    }
    let wrench: Vec<&Wrench> = blocks.iter().flat_map(|b| &b.wrench).collect();
    out.clear();
    for d in dirs {
        c.clear();
        c.extend(wrench.iter().map(|w| -w.dot(d)));
        out.push(match fb.solve(c, scratch) {
            Solved::Optimal(v) => {
                let (mut point, mut scale) = (*offset, d.dot(offset).abs());
                for (j, x) in scratch.basic(n) {
                    point += wrench[j] * x;
                    scale += (x * c[j]).abs();
                }
                let value = d.dot(offset) - v;
                let (gap, accuracy) = match prove_optimum(dense, rhs, n, c, scratch, v, vs) {
                    Ok(g) => (
                        verify::sum_up(
                            g,
                            verify::dot_error(d.as_slice(), offset.as_slice()) + verify::add_error(value),
                        ),
                        Accuracy::Full,
                    ),
                    Err(_) => (0.0, Accuracy::Unproven),
                };
                SupportOutcome::Bounded {
                    value,
                    point,
                    scale,
                    gap,
                    accuracy,
                }
            }
            Solved::Unbounded(j) => SupportOutcome::Unbounded {
                ray: scratch.ray(n, j).map(|(i, x)| wrench[i] * x).sum(),
                accuracy: ray_accuracy(dense, n, c, scratch, j, vs),
            },
            Solved::Cap => return Err(Global::Trouble(SolverTrouble::MaxIterations)),
        });
    }
    Ok(())
}

/// Origin membership: each block feasible (else Phi is empty), then one dense LP over all
/// blocks with the torque rows and the six rows `sum_c w_c lambda_c = -offset`.
pub(crate) fn contains_origin(blocks: &[CoupledBlock], offset: &Wrench) -> Membership {
    let mut ws = LpWorkspace::default();
    for b in blocks {
        match feasible_basis(b, &mut ws) {
            Ok(()) => {}
            Err(Global::Infeasible) => return Membership::Infeasible,
            // A block found empty without a Farkas certificate: no verdict.
            Err(Global::AlmostInfeasible) => return Membership::Undetermined,
            Err(Global::Trouble(t)) => return Membership::SolverTrouble(t),
        }
    }
    let n = dense_pinned(blocks, offset, [true; 6], &mut ws);
    let LpWorkspace {
        dense,
        rhs,
        fb,
        scratch,
        verify: vs,
        ..
    } = &mut ws;
    match simplex::phase1_into(dense, rhs, n, fb, scratch) {
        // Inside only when the phase-1 basis is proven feasible, floating-point error included.
        Ok(true) => {
            let (cols, x): (Vec<usize>, Vec<Real>) = fb.basic().unzip();
            match verify::prove_feasible(dense, rhs, n, &cols, &x, vs) {
                Ok(()) => Membership::Inside,
                Err(_) => Membership::Undetermined,
            }
        }
        // Outside only with a Farkas certificate (the origin's rows separated from the cone).
        Ok(false) if super::farkas::certified_infeasible(dense, rhs) => Membership::Outside,
        Ok(false) => Membership::Undetermined,
        Err(CapReached) => Membership::SolverTrouble(SolverTrouble::MaxIterations),
    }
}
