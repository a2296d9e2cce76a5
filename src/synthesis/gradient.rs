//! The derivative of a pipe's worst margin with respect to the torque command.
//!
//! A sample's margin is Theorem 1's margin toward its sense, `min_k -h_k(d) - tol` with
//! `d = -sense e` over the orientations `k` ([`crate::sliding::SlidingVerdict::margin`]); the
//! pipe's worst margin is the smallest over its samples ([`PipeMargin::worst`]). By the envelope
//! theorem on each LP, `d(-h_k(d)) / d tau = y_k`, the optimal duals of the torque rows
//! ([`crate::wrench::SupportDetail::torque_gradient`]); the worst margin's derivative is that of
//! the orientation and sample that attain both minima. The sign band `tol` (about `1e-9` of the
//! values' scale) is held fixed: it is far below any finite-difference step's effect.
//!
//! Where that is not a derivative it is flagged ([`MarginGradient::differentiable`] false), with
//! one element of the generalized gradient (the attaining sample's and orientation's): a tie
//! between orientations or between samples within Theorem 1's sign band
//! ([`crate::sliding::SIGN_REL`] of the values' scale), or a degenerate optimal basis.

use super::{Condition, PipeMargin, PreparedPipe};
use crate::error::Result;
use crate::grasp::Command;
use crate::math::{Point3, Real, Wrench};
use crate::sensitivity::{pick, NoGradient, TorqueGradient};
use crate::sliding::SIGN_REL;
use crate::wrench::{Method, Phi};

/// A pipe's worst margin under one command with its derivative with respect to the command.
#[derive(Clone, Debug, PartialEq)]
pub struct MarginGradient {
    /// The worst margin (N) over both conditions, on the simplex path ([`PipeMargin::worst`]).
    pub margin: Real,
    /// The sample that attains it (an index into [`PreparedPipe::samples`]).
    pub sample: usize,
    /// That sample's centre of gravity.
    pub p_g: Point3,
    /// That sample's condition.
    pub condition: Condition,
    /// `d margin / d tau` in the scene's command form: one entry per actuator in actuator order
    /// (per joint, finger by finger, for a hand with one actuator per joint); 0 for a held
    /// actuator, whose torque is free.
    pub torques: Vec<Real>,
    /// Whether `torques` is the derivative: `false` at a tie between samples or orientations
    /// within the sign band, or at a degenerate optimum, where it is one element of the
    /// generalized gradient (a one-sided derivative a subgradient method can use).
    pub differentiable: bool,
}

/// Why a pipe's worst margin has no derivative under a command.
#[derive(Clone, Debug, PartialEq)]
pub enum NoMarginGradient {
    /// The pipe has no worst margin: some sample lies outside U_G, has no equilibrium, no
    /// full-accuracy value or an unbounded Phi along its direction (the pipe is unstable
    /// whatever the margins). The margin evaluation, which counts them.
    NoWorst(PipeMargin),
    /// A sample's support has no derivative on the simplex path.
    Sample {
        /// The sample.
        sample: usize,
        /// Why.
        why: NoGradient,
    },
}

impl PreparedPipe {
    /// The worst margin under `command` (the scene's form, as [`PreparedPipe::margin`] takes it)
    /// with its derivative with respect to the command (the module docs), or why it has none.
    ///
    /// # Errors
    /// A command of the wrong shape or with a non-finite torque.
    pub fn margin_gradient(
        &self,
        command: &Command,
    ) -> Result<std::result::Result<MarginGradient, NoMarginGradient>> {
        let mut ws = super::MarginWorkspace::default();
        let m = self.margin(command, Method::Simplex, None, &mut ws)?;
        let Some(margin) = m.worst() else {
            return Ok(Err(NoMarginGradient::NoWorst(m)));
        };
        let phi_command = self.phi_command(command);
        // Per sample: (value, scale, gradient, differentiable at the sample).
        let mut per = Vec::with_capacity(self.samples().len());
        for (i, s) in self.samples().iter().enumerate() {
            let Ok(phis) = &s.phis else {
                return Ok(Err(NoMarginGradient::NoWorst(m)));
            };
            match self.sample_gradient(i, phis, &phi_command)? {
                Ok(g) => per.push(g),
                Err(why) => return Ok(Err(NoMarginGradient::Sample { sample: i, why })),
            }
        }
        let best = (0..per.len())
            .min_by(|&a, &b| per[a].0.value.total_cmp(&per[b].0.value))
            .unwrap_or(0);
        let scale = per.iter().map(|p| p.1).fold(0.0, Real::max);
        let band = SIGN_REL * scale.max(Real::MIN_POSITIVE);
        let tie = per
            .iter()
            .enumerate()
            .any(|(i, p)| i != best && (p.0.value - per[best].0.value).abs() <= band);
        let (g, _) = per.swap_remove(best);
        let s = &self.samples()[best];
        Ok(Ok(MarginGradient {
            margin,
            sample: best,
            p_g: s.p_g,
            condition: s.condition,
            torques: self.with_held(g.torques),
            differentiable: g.differentiable && !tie,
        }))
    }

    /// `d margin / d tau` of sample `i` under `command` (the scene's form), as one list in
    /// actuator order with 0 for held actuators; `None` without a derivative there.
    ///
    /// # Errors
    /// As [`PreparedPipe::margin_gradient`].
    pub(super) fn gradient(&self, i: usize, command: &Command) -> Result<Option<Vec<Real>>> {
        let Ok(phis) = &self.samples()[i].phis else {
            return Ok(None);
        };
        Ok(self
            .sample_gradient(i, phis, &self.phi_command(command))?
            .ok()
            .map(|(g, _)| self.with_held(g.torques)))
    }

    /// A gradient in the Phis' command form spread over the hand's actuators (0 where held).
    fn with_held(&self, g: Vec<Real>) -> Vec<Real> {
        if self.held.is_empty() {
            return g;
        }
        let mut free = g.into_iter();
        self.held
            .iter()
            .map(|&h| if h { 0.0 } else { free.next().unwrap_or(0.0) })
            .collect()
    }

    /// Sample `i`'s value `min_k -h_k(d)` (its margin before the sign band) under `command` in
    /// the Phis' form, with `d` its gradient in that form and the values' scale; or why it has
    /// no derivative (an orientation without a bounded optimum). `phis` are the sample's.
    fn sample_gradient(
        &self,
        i: usize,
        phis: &[Phi],
        command: &Command,
    ) -> Result<std::result::Result<(TorqueGradient, Real), NoGradient>> {
        let s = &self.samples()[i];
        let e = s.dir.into_inner();
        let d = -Wrench::new(e.x, e.y, e.z, 0.0, 0.0, 0.0) * s.sense.sign();
        let mut values = Vec::with_capacity(phis.len());
        for (k, phi) in phis.iter().enumerate() {
            let mut phi: Phi = phi.clone();
            phi.set_command(command)?;
            let (value, scale, detail, g) =
                match crate::sensitivity::bounded(phi.support_detail(&d, Method::Simplex), k) {
                    Ok(b) => b,
                    Err(why) => return Ok(Err(why)),
                };
            let grad = g.concat().into_iter().map(|v| -v).collect();
            values.push((-value, scale, grad, detail.degenerate));
        }
        let scale = values.iter().map(|v| v.1).fold(0.0, Real::max);
        Ok(Ok((pick(&values, |a, b| a < b), scale)))
    }
}
