//! Newton's method on the KKT system of an active set, and the small dense solves it uses.

use super::scratch::{slide_dirs, ExactScratch, Soc, SocData};
use super::{ACCEPT_REL, MAX_NEWTON, NEWTON_REL};
use crate::math::{Real, Vector3};

/// Packs the active set into the Newton unknowns `z = [y | x_active | (beta, phi) | f]`.
pub(super) fn pack(s: &mut ExactScratch, m: usize) {
    s.z.clear();
    s.z.extend_from_slice(&s.y[..m]);
    s.z.extend(s.lin.iter().flatten());
    for st in &s.state {
        match st {
            Soc::Off => {}
            Soc::Slide { beta, cs } => s.z.extend([*beta, cs.1.atan2(cs.0)]),
            Soc::Stick(f) => s.z.extend(f.iter()),
        }
    }
}

/// Unpacks `z` into the active set.
pub(super) fn unpack(s: &mut ExactScratch, m: usize, z: &[Real]) {
    s.y[..m].copy_from_slice(&z[..m]);
    let mut i = m;
    for x in s.lin.iter_mut().flatten() {
        *x = z[i];
        i += 1;
    }
    for st in &mut s.state {
        match st {
            Soc::Off => {}
            Soc::Slide { beta, cs } => {
                *beta = z[i];
                *cs = (z[i + 1].cos(), z[i + 1].sin());
                i += 2;
            }
            Soc::Stick(f) => {
                *f = Vector3::new(z[i], z[i + 1], z[i + 2]);
                i += 3;
            }
        }
    }
}

/// What the KKT rows read at the current active set (borrowed from the scratch).
struct Rows<'s> {
    /// Torque rows.
    m: usize,
    /// Unknowns (and rows).
    n_z: usize,
    lin: &'s [Option<Real>],
    lin_a: &'s [Real],
    c_lin: &'s [Real],
    state: &'s [Soc],
    soc: &'s [SocData],
    trig: &'s [(Vector3, Vector3, Vector3)],
    a: &'s [Vector3],
    q: &'s [Vector3],
    y: &'s [Real],
}

/// The residual rows being written, their magnitudes, and the Jacobian when asked.
struct Out<'s> {
    res: &'s mut Vec<Real>,
    res_scale: &'s mut Vec<Real>,
    jm: Option<&'s mut Vec<Real>>,
}

impl Out<'_> {
    /// Sets Jacobian entry `(r, c)` when the Jacobian is asked for.
    fn jac(&mut self, n_z: usize, r: usize, c: usize, v: Real) {
        if let Some(j) = self.jm.as_deref_mut() {
            j[r * n_z + c] = v;
        }
    }
}

impl Rows<'_> {
    /// Primal rows: `sum_j A_kj x_j + sum_c a_ck . f_c - tau_k` (started at `-tau`).
    fn primal(&self, out: &mut Out<'_>) {
        let (m, n_z, n_lin) = (self.m, self.n_z, self.lin.len());
        let mut col = m;
        for (j, x) in self.lin.iter().enumerate() {
            if let Some(x) = x {
                for k in 0..m {
                    let akj = self.lin_a[k * n_lin + j];
                    out.res[k] += akj * x;
                    out.res_scale[k] += (akj * x).abs();
                    out.jac(n_z, k, col, akj);
                }
                col += 1;
            }
        }
        for (j, st) in self.state.iter().enumerate() {
            let sd = &self.soc[j];
            match st {
                Soc::Off => {}
                Soc::Slide { beta, .. } => {
                    let (fhat, _, e_perp) = self.trig[j];
                    for k in 0..m {
                        let ak = self.a[j * m + k];
                        out.res[k] += ak.dot(&fhat) * beta;
                        out.res_scale[k] += ak.norm() * fhat.norm() * beta.abs();
                        out.jac(n_z, k, col, ak.dot(&fhat));
                        out.jac(n_z, k, col + 1, ak.dot(&e_perp) * sd.mu * beta);
                    }
                    col += 2;
                }
                Soc::Stick(f) => {
                    for k in 0..m {
                        let ak = self.a[j * m + k];
                        out.res[k] += ak.dot(f);
                        out.res_scale[k] += ak.norm() * f.norm();
                        for i in 0..3 {
                            out.jac(n_z, k, col + i, ak[i]);
                        }
                    }
                    col += 3;
                }
            }
        }
    }

    /// Dual rows of the explicit columns: `c_j - sum_k A_kj y_k`.
    fn dual_linear(&self, out: &mut Out<'_>) -> usize {
        let (m, n_z, n_lin) = (self.m, self.n_z, self.lin.len());
        let mut row = m;
        for (j, x) in self.lin.iter().enumerate() {
            if x.is_some() {
                let mut r = self.c_lin[j];
                let mut sc = self.c_lin[j].abs();
                for k in 0..m {
                    let akj = self.lin_a[k * n_lin + j];
                    r -= akj * self.y[k];
                    sc += (akj * self.y[k]).abs();
                    out.jac(n_z, row, k, -akj);
                }
                out.res.push(r);
                out.res_scale.push(sc);
                row += 1;
            }
        }
        row
    }

    /// Dual rows of the Coulomb contacts from `row`: the dual slack `sigma_c = q_c - A_c^T y`
    /// along the sliding force and its normal (sliding), or whole (sticking).
    fn dual_cones(&self, out: &mut Out<'_>, mut row: usize) {
        let (m, n_z) = (self.m, self.n_z);
        let mut col = m + self.lin.iter().flatten().count();
        for (j, st) in self.state.iter().enumerate() {
            let sd = &self.soc[j];
            if *st == Soc::Off {
                continue;
            }
            let mut sg = self.q[j];
            let mut sc = self.q[j].norm();
            for k in 0..m {
                sg -= self.a[j * m + k] * self.y[k];
                sc += self.a[j * m + k].norm() * self.y[k].abs();
            }
            match st {
                Soc::Off => {}
                Soc::Slide { .. } => {
                    let (fhat, e, e_perp) = self.trig[j];
                    out.res.push(sg.dot(&fhat));
                    out.res.push(sg.dot(&e_perp));
                    out.res_scale.push(sc * fhat.norm());
                    out.res_scale.push(sc);
                    for k in 0..m {
                        let ak = self.a[j * m + k];
                        out.jac(n_z, row, k, -ak.dot(&fhat));
                        out.jac(n_z, row + 1, k, -ak.dot(&e_perp));
                    }
                    out.jac(n_z, row, col + 1, sd.mu * sg.dot(&e_perp));
                    out.jac(n_z, row + 1, col + 1, -sg.dot(&e));
                    row += 2;
                    col += 2;
                }
                Soc::Stick(_) => {
                    for i in 0..3 {
                        out.res.push(sg[i]);
                        out.res_scale.push(sc);
                        for k in 0..m {
                            out.jac(n_z, row + i, k, -self.a[j * m + k][i]);
                        }
                    }
                    row += 3;
                    col += 3;
                }
            }
        }
    }
}

/// The KKT residual at the current active set into `s.res` (with the magnitude of each row's
/// terms in `s.res_scale`); with `jac`, the Jacobian too (row-major, `N x N`).
pub(super) fn residual(s: &mut ExactScratch, m: usize, jac: bool) {
    let n_z = s.z.len();
    let ExactScratch {
        soc,
        a,
        q,
        c_lin,
        state,
        lin,
        y,
        res,
        res_scale,
        jac: jm,
        tau,
        lin_a,
        trig,
        ..
    } = s;
    trig.clear();
    trig.extend(state.iter().zip(soc.iter()).map(|(st, sd)| match st {
        Soc::Slide { cs, .. } => slide_dirs(sd, *cs),
        _ => (Vector3::zeros(), Vector3::zeros(), Vector3::zeros()),
    }));
    res.clear();
    res_scale.clear();
    res.extend(tau.iter().map(|t| -t));
    res_scale.extend(tau.iter().map(|t| t.abs()));
    if jac {
        jm.clear();
        jm.resize(n_z * n_z, 0.0);
    }
    let rows = Rows {
        m,
        n_z,
        lin,
        lin_a,
        c_lin,
        state,
        soc,
        trig,
        a,
        q,
        y,
    };
    let mut out = Out {
        res,
        res_scale,
        jm: jac.then_some(jm),
    };
    rows.primal(&mut out);
    let row = rows.dual_linear(&mut out);
    rows.dual_cones(&mut out, row);
    debug_assert_eq!(res.len(), n_z);
}

/// The largest residual relative to its row's magnitude.
pub(super) fn rel_residual(s: &ExactScratch) -> Real {
    s.res
        .iter()
        .zip(&s.res_scale)
        .map(|(r, sc)| r.abs() / sc.max(Real::MIN_POSITIVE))
        .fold(0.0, Real::max)
}

/// The merit of a Newton point: the sum of squared relative residuals.
pub(super) fn merit(s: &ExactScratch) -> Real {
    s.res
        .iter()
        .zip(&s.res_scale)
        .map(|(r, sc)| (r / sc.max(Real::MIN_POSITIVE)).powi(2))
        .sum()
}

/// Newton's method on the KKT system of the current active set, from the current point.
/// `false` when it does not converge (a singular system, no progress).
pub(super) fn newton(s: &mut ExactScratch, m: usize) -> bool {
    pack(s, m);
    let n_z = s.z.len();
    residual(s, m, true);
    let mut err = rel_residual(s);
    let mut mer = merit(s);
    for _ in 0..MAX_NEWTON {
        if err <= NEWTON_REL {
            return true;
        }
        // Solve J dz = -res with each row equilibrated (partial pivoting is then unit-free).
        s.dz.clear();
        s.dz.extend(s.res.iter().map(|r| -r));
        if !lu_solve(&mut s.jac, &mut s.dz, n_z, &mut s.piv) {
            return err <= ACCEPT_REL;
        }
        s.z_start.clear();
        s.z_start.extend_from_slice(&s.z);
        let mut t = 1.0;
        let mut improved = false;
        for halving in 0..20 {
            s.z.clear();
            s.z.extend(s.z_start.iter().zip(&s.dz).map(|(z, d)| z + t * d));
            let z = std::mem::take(&mut s.z);
            unpack(s, m, &z);
            s.z = z;
            residual(s, m, false);
            let (e, me) = (rel_residual(s), merit(s));
            if me < mer || e <= NEWTON_REL {
                err = e;
                mer = me;
                improved = true;
                break;
            }
            // At the rounding floor a full step cannot improve: accept where we are.
            if halving == 0 && err <= ACCEPT_REL {
                break;
            }
            t *= 0.5;
        }
        if !improved {
            let z = std::mem::take(&mut s.z_start);
            unpack(s, m, &z);
            s.z.clear();
            s.z.extend_from_slice(&z);
            s.z_start = z;
            return err <= ACCEPT_REL;
        }
        residual(s, m, true);
    }
    err <= ACCEPT_REL
}

/// Gaussian elimination with partial pivoting on a row-equilibrated copy: solves `a x = rhs`
/// in place (`rhs` becomes `x`); `false` for a singular matrix.
pub(super) fn lu_solve(a: &mut [Real], rhs: &mut [Real], n: usize, piv: &mut Vec<usize>) -> bool {
    if n == 1 {
        rhs[0] /= a[0];
        return a[0] != 0.0 && rhs[0].is_finite();
    }
    if n == 2 {
        // Cramer's rule, refused below a relative determinant of 1e-14 (as the pivot test).
        let (p, q, r, t) = (a[0], a[1], a[2], a[3]);
        let det = p * t - q * r;
        let mag = (p * t).abs().max((q * r).abs());
        if det.is_nan() || det.abs() <= 1e-14 * mag {
            return false;
        }
        let (b0, b1) = (rhs[0], rhs[1]);
        rhs[0] = (b0 * t - q * b1) / det;
        rhs[1] = (p * b1 - r * b0) / det;
        return rhs.iter().all(|v| v.is_finite());
    }
    for i in 0..n {
        let r = a[i * n..(i + 1) * n]
            .iter()
            .fold(0.0, |s: Real, v| s.max(v.abs()));
        if !(r > 0.0 && r.is_finite()) {
            return false;
        }
        a[i * n..(i + 1) * n].iter_mut().for_each(|v| *v /= r);
        rhs[i] /= r;
    }
    piv.clear();
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| a[i * n + k].abs().total_cmp(&a[j * n + k].abs()))
            .unwrap_or(k);
        if a[p * n + k].abs() < 1e-14 {
            return false;
        }
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
            rhs.swap(k, p);
        }
        piv.push(p);
        for i in k + 1..n {
            let f = a[i * n + k] / a[k * n + k];
            if f != 0.0 {
                for j in k..n {
                    a[i * n + j] -= f * a[k * n + j];
                }
                rhs[i] -= f * rhs[k];
            }
        }
    }
    for k in (0..n).rev() {
        let mut v = rhs[k];
        for j in k + 1..n {
            v -= a[k * n + j] * rhs[j];
        }
        rhs[k] = v / a[k * n + k];
    }
    rhs.iter().all(|v| v.is_finite())
}
