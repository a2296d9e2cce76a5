//! Certified verdicts: whether a Theorem 1 arrow of the model also holds under the exact
//! Coulomb cone at each of a finite set of orientations.
//!
//! **What "certified" means, exactly.** An arrow is certified when Theorem 1 gives the same
//! sense with the exact cone `|f_t| <= mu f_n` (the model's `mu`) at these N orientations (the
//! ones of the [`Certification`], palm-crossing ones skipped when asked), every value at full
//! solver accuracy and clear of the sign band by more than its error bound. It says nothing about
//! the orientations between them, other friction coefficients or unmodelled contacts: it is a
//! check at these N orientations, not a statement about the real object.
//!
//! A scene's verdicts rest on its friction model (the paper's inscribed pyramid lies inside the
//! Coulomb cone, so its Phi is smaller than the true one) and on its orientation set (the
//! nominal orientation alone, in the paper's figures). A [`Certification`] names what the
//! verdicts must also survive: the exact Coulomb cone `|f_t| <= mu f_n` of the same `mu`, at
//! every orientation of a set. Each verdict then says ([`Certainty`]) whether it is
//! certified, holds for the model only, or is no arrow at all.
//!
//! The check runs Theorem 1 again under the exact cone over the set (the exact-cone fast path
//! of [`crate::wrench`], clarabel only where a certificate cannot be completed), cell by cell,
//! only where the model shows an arrow. An arrow is certified when the same sense holds there:
//! the exact Phi contains the pyramid's, and more orientations only widen the extremes, so a
//! certified arrow is always a model arrow.
//!
//! **Palm-crossing orientations.** With [`Certification::skip_palm_crossing`] (on for
//! [`Certification::paper_tilts`]), an orientation in which the object would cross the palm
//! plane at that `p_G` is impossible there: the palm stops the object before it turns that far.
//! It is skipped ([`Scene::skip_palm_crossing`]); every other failure (no enveloping posture,
//! no equilibrium) at any orientation leaves the arrow uncertified.

use crate::diagram::{
    force_flow, AxisFlow, CellState, CellWorkspace, Certainty, Diagram, FlowAxis, Grid, Scene, ValidScene,
};
use crate::error::{check_finite, Error, Result, Subject};
use crate::friction::{ConeKind, FrictionModel};
use crate::math::{Real, Rotation3, Vector3};
use crate::pipe::{PipeSampling, PipeSearch, VirtualPipe};
use crate::wrench::Method;

/// What a certified verdict must survive: the exact Coulomb cone over an orientation set.
#[derive(Clone, Debug, PartialEq)]
pub struct Certification {
    orientations: Vec<Rotation3>,
    skip_palm_crossing: bool,
}

impl Certification {
    /// A certification over `orientations` (object rotations about `p_G`, applied as a scene's
    /// orientations are).
    ///
    /// # Errors
    /// An empty set, or a non-finite rotation (naming its index).
    pub fn try_new(orientations: Vec<Rotation3>, skip_palm_crossing: bool) -> Result<Self> {
        if orientations.is_empty() {
            return Err(Error::DimensionMismatch {
                what: Subject::Named("certification orientation set"),
                expected: 1,
                got: 0,
            });
        }
        for (index, r) in orientations.iter().enumerate() {
            check_finite(Subject::Orientation { index }, r.coords.as_slice())?;
        }
        Ok(Self {
            orientations,
            skip_palm_crossing,
        })
    }

    /// The tilts `R = R_y(b) R_x(a)` for every `a` in `a_deg` and `b` in `b_deg` (degrees, `a`
    /// fastest), palm-crossing orientations skipped.
    ///
    /// # Errors
    /// Empty or non-finite angle lists.
    pub fn tilts(a_deg: &[Real], b_deg: &[Real]) -> Result<Self> {
        check_finite(Subject::Named("tilt angles"), a_deg)?;
        check_finite(Subject::Named("tilt angles"), b_deg)?;
        let rotations = b_deg
            .iter()
            .flat_map(|b| {
                a_deg.iter().map(move |a| {
                    Rotation3::from_axis_angle(&Vector3::y_axis(), b.to_radians())
                        * Rotation3::from_axis_angle(&Vector3::x_axis(), a.to_radians())
                })
            })
            .collect();
        Self::try_new(rotations, true)
    }

    /// The robust figures' set: `R_y(b) R_x(a)`, `a, b` in `{-5, 0, +5}` degrees (9
    /// orientations, the nominal one included), palm-crossing orientations skipped.
    #[must_use]
    pub fn paper_tilts() -> Self {
        Self::tilts(&[-5.0, 0.0, 5.0], &[-5.0, 0.0, 5.0]).expect("finite preset angles")
    }

    /// The orientation set.
    #[must_use]
    pub fn orientations(&self) -> &[Rotation3] {
        &self.orientations
    }

    /// Whether palm-crossing orientations are skipped (module docs).
    #[must_use]
    pub fn skip_palm_crossing(&self) -> bool {
        self.skip_palm_crossing
    }

    /// The scene verdicts are certified under: the model scene's hand, command, object and
    /// envelopment, with the exact Coulomb cone of the model's `mu` over this orientation set,
    /// on the default solver path.
    ///
    /// # Errors
    /// As [`Scene::validate`] (the model scene was valid, so only a coupled hand can fail).
    pub fn robust_scene(&self, model: &ValidScene) -> Result<ValidScene> {
        let m = model.scene();
        let friction = FrictionModel::try_new(m.friction.mu(), m.friction.edges(), ConeKind::Exact)?;
        Scene {
            friction,
            orientations: self.orientations.clone(),
            skip_palm_crossing: self.skip_palm_crossing,
            method: match m.method {
                Method::Clarabel => Method::Clarabel,
                Method::Auto | Method::Simplex => Method::Auto,
            },
            ..m.clone()
        }
        .validate()
    }
}

/// The certainty of each axis of a model cell from the robust cell at the same `p_G`: an arrow
/// is certified when the robust cell slides the same way along that axis (a robust cell without
/// a verdict, a reduced-accuracy one included, certifies nothing).
pub(crate) fn certainties(model: &[AxisFlow], robust: &CellState) -> Vec<Certainty> {
    let robust_sense = |name: &str| match robust {
        CellState::Flow { axes, .. } => axes
            .iter()
            .find(|r| r.name == name)
            .and_then(|r| r.verdict.slides),
        _ => None,
    };
    model
        .iter()
        .map(|a| match a.verdict.slides {
            None => Certainty::NoArrow,
            Some(sense) if robust_sense(&a.name) == Some(sense) => Certainty::Certified,
            Some(_) => Certainty::ModelOnly,
        })
        .collect()
}

/// A force-flow diagram of the model scene ([`force_flow`]) with every flow cell's axes
/// certified against `cert` ([`AxisFlow::certainty`]). Cells and verdicts are the model's,
/// unchanged; the robust evaluation runs only where the model shows an arrow (in parallel with
/// the `parallel` feature, like the diagram).
///
/// # Errors
/// As [`force_flow`] and [`Certification::robust_scene`].
pub fn certified_diagram(
    model: &ValidScene,
    cert: &Certification,
    grid: &Grid,
    axes: &[FlowAxis],
) -> Result<Diagram> {
    let mut d = force_flow(model, grid, axes)?;
    let robust = cert.robust_scene(model)?;
    let todo: Vec<usize> = d
        .cells
        .iter()
        .enumerate()
        .filter(|(_, c)| matches!(&c.state, CellState::Flow { axes, .. } if axes.iter().any(|a| a.verdict.slides.is_some())))
        .map(|(k, _)| k)
        .collect();
    let one = |ws: &mut CellWorkspace, &k: &usize| -> Result<(usize, CellState)> {
        Ok((k, robust.evaluate_in(&d.cells[k].p_g, axes, ws)?))
    };
    #[cfg(feature = "parallel")]
    let robust_cells: Vec<Result<(usize, CellState)>> = {
        use rayon::prelude::*;
        todo.par_iter().map_init(CellWorkspace::default, one).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let robust_cells: Vec<Result<(usize, CellState)>> = {
        let mut ws = CellWorkspace::default();
        todo.iter().map(|k| one(&mut ws, k)).collect()
    };
    for c in &mut d.cells {
        if let CellState::Flow { axes, .. } = &mut c.state {
            axes.iter_mut()
                .for_each(|a| a.certainty = Some(Certainty::NoArrow));
        }
    }
    d.certified_orientations = Some(cert.orientations().len());
    for r in robust_cells {
        let (k, state) = r?;
        if let CellState::Flow { axes, .. } = &mut d.cells[k].state {
            let cs = certainties(axes, &state);
            for (a, c) in axes.iter_mut().zip(cs) {
                a.certainty = Some(c);
            }
        }
    }
    Ok(d)
}

/// Counts of a certified diagram's arrows: `(certified, model only)` over every flow cell and
/// shown axis.
#[must_use]
pub fn arrow_counts(d: &Diagram) -> (usize, usize) {
    let (mut yes, mut no) = (0, 0);
    for c in &d.cells {
        if let CellState::Flow { axes, .. } = &c.state {
            for a in axes {
                match a.certainty {
                    Some(Certainty::Certified) => yes += 1,
                    Some(Certainty::ModelOnly) => no += 1,
                    Some(Certainty::NoArrow) | None => {}
                }
            }
        }
    }
    (yes, no)
}

/// A pipe search on the model scene and under the certification. A pipe is certified when it
/// is stable on the model scene and under the certification (as an arrow is certified only
/// where the model shows it), so only the model's stable candidates are searched again:
/// `model` holds every candidate with [`crate::pipe::TransitionReport::certified`] set, and
/// `certified` the reports under the certification of the model-stable ones (their margins,
/// exclusions and the widest pipe stable under both).
#[derive(Clone, Debug, PartialEq)]
pub struct CertifiedSearch {
    /// The model search, each candidate marked.
    pub model: PipeSearch,
    /// The model-stable candidates under the certification.
    pub certified: PipeSearch,
}

/// [`crate::pipe::widest_pipe`] on the model scene, then every model-stable candidate under
/// `cert` ([`CertifiedSearch`]).
///
/// # Errors
/// As [`crate::pipe::widest_pipe`] and [`Certification::robust_scene`].
pub fn certified_search(
    model: &ValidScene,
    cert: &Certification,
    template: &VirtualPipe,
    axis_offsets: &[Vector3],
    radii: &[Real],
    sampling: &PipeSampling,
) -> Result<CertifiedSearch> {
    let robust = cert.robust_scene(model)?;
    let mut m = crate::pipe::widest_pipe(model, template, axis_offsets, radii, sampling)?;
    let mut tried = Vec::new();
    for c in &mut m.tried {
        if c.stable {
            let mut r = crate::pipe::transition_stability(&robust, &c.pipe, sampling)?;
            c.certified = Some(r.stable);
            r.certified = Some(r.stable);
            tried.push(r);
        } else {
            c.certified = Some(false);
        }
    }
    if let Some(w) = &mut m.widest {
        w.certified = tried.iter().find(|t| t.pipe == w.pipe).map(|t| t.stable);
    }
    let widest = crate::pipe::widest_of(&tried);
    Ok(CertifiedSearch {
        model: m,
        certified: PipeSearch { tried, widest },
    })
}
