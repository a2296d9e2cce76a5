//! The paper's presets (Kaneko, Higashimori, Tsuji; the simulation model of its Figs. 7-12 as
//! reconstructed): the three-fingered hand, its torque command and friction, the sphere and the
//! tsuzumi, and the five figures' grids.
//!
//! Frame: the palm is the plane `z = 0` facing `-z`; the object hangs below it. Gravity
//! `Mg = (0, 0, -1)` N at `p_G`; the goal (the palm) is `+z`.
//!
//! | finger | base (m)         | closing direction w |
//! |--------|------------------|---------------------|
//! | 0      | ( 0.20,  0.00, 0) | (-1, 0, 0)         |
//! | 1      | (-0.20,  0.12, 0) | (+1, 0, 0)         |
//! | 2      | (-0.20, -0.12, 0) | (+1, 0, 0)         |
//!
//! Joint axes `a = w x e_z`; at zero angles link 1 (0.40 m) points straight down and link 2
//! (0.30 m) continues it; links are capsules of radius 0.025 m; both joints are limited to
//! `[-45, 180]` degrees; the torque command is `(0.5, 0.1)` N m per finger, positive closing.
//! Friction: `mu = tan(pi / 18)`, inscribed pyramid with `L = 8` edges.

use crate::friction::FrictionModel;
use crate::geometry::{Object, Shape};
use crate::kinematics::{Finger, Hand, Joint};
use crate::math::{Isometry3, Point3, Real, Rotation3, UnitVector3, Vector3};

/// Link 1 length (m).
pub const LINK1: Real = 0.40;
/// Link 2 length (m).
pub const LINK2: Real = 0.30;
/// Link capsule radius (m): half the paper's link thickness d = 0.05 m.
pub const LINK_RADIUS: Real = 0.025;
/// The torque command of every finger (N m).
pub const TORQUES: [Real; 2] = [0.5, 0.1];
/// Sphere radius and tsuzumi end radius R (m).
pub const R: Real = 0.2;
/// Tsuzumi half-length h (m).
pub const TSUZUMI_HALF_LENGTH: Real = 0.3;

/// Finger bases and closing directions, in the table's order.
pub const FINGERS: [([Real; 3], [Real; 3]); 3] = [
    ([0.20, 0.0, 0.0], [-1.0, 0.0, 0.0]),
    ([-0.20, 0.12, 0.0], [1.0, 0.0, 0.0]),
    ([-0.20, -0.12, 0.0], [1.0, 0.0, 0.0]),
];

/// The paper hand.
#[must_use]
pub fn hand() -> Hand {
    let lim = (-45.0_f64.to_radians(), 180.0_f64.to_radians());
    let fingers = FINGERS
        .iter()
        .map(|(b, w)| {
            let base = Point3::from(*b);
            let axis = UnitVector3::new_normalize(Vector3::from(*w).cross(&Vector3::z()));
            let j1 = Joint::new(base, axis);
            let j2 = Joint::new(base - Vector3::z() * LINK1, axis);
            let tip = base - Vector3::z() * (LINK1 + LINK2);
            Finger::try_new(vec![j1, j2], tip, LINK_RADIUS, vec![lim, lim])
                .expect("the preset finger is valid")
        })
        .collect();
    Hand::try_new(fingers, Point3::origin(), -Vector3::z()).expect("the preset palm is valid")
}

/// The torque command of every finger, in the hand's order.
#[must_use]
pub fn torques() -> Vec<Vec<Real>> {
    vec![TORQUES.to_vec(); 3]
}

/// `mu = tan(pi / 18)`, inscribed pyramid, `L = 8`.
#[must_use]
pub fn friction() -> FrictionModel {
    FrictionModel::inscribed((std::f64::consts::PI / 18.0).tan(), 8).expect("valid preset")
}

/// The weight force `Mg` (N).
#[must_use]
pub fn weight() -> Vector3 {
    Vector3::new(0.0, 0.0, -1.0)
}

/// The sphere of radius `R` at `p_g`.
#[must_use]
///
/// # Panics
/// On a non-finite `p_g`.
pub fn sphere(p_g: Point3) -> Object {
    Object::try_new(Shape::sphere(R).expect("valid preset"), at(p_g), weight()).expect("a finite p_G")
}

/// The tsuzumi with middle radius `r` (0.3 convex, 0.2 cylinder, 0.1 concave), axis along `y`
/// in its nominal orientation, at `p_g`.
///
/// # Errors
/// A middle radius that is not positive and finite, or a non-finite `p_g`.
pub fn tsuzumi(r: Real, p_g: Point3) -> crate::Result<Object> {
    Object::try_new(Shape::tsuzumi(r, R, TSUZUMI_HALF_LENGTH)?, at(p_g), weight())
}

fn at(p_g: Point3) -> Isometry3 {
    Isometry3::from_parts(p_g.coords.into(), Rotation3::identity())
}

/// A figure of the paper: the object, the plane and the grid, as reconstructed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Figure {
    /// `fig8a`, `fig8b`, `fig10`, `fig11`, `fig12`.
    pub name: &'static str,
    /// `None` for the sphere, `Some(r)` for the tsuzumi of middle radius `r`.
    pub tsuzumi: Option<Real>,
    /// The fixed coordinate: `(axis index, value)` (y = 0 for 8(a), z = const otherwise).
    pub fixed: (usize, Real),
    /// First in-plane axis index and its range.
    pub u: (usize, Real, Real),
    /// Second in-plane axis index and its range.
    pub v: (usize, Real, Real),
}

impl Figure {
    /// The object of this figure at `p_g`.
    ///
    /// # Panics
    /// On a non-finite `p_g`.
    #[must_use]
    pub fn object(&self, p_g: Point3) -> Object {
        match self.tsuzumi {
            None => sphere(p_g),
            Some(r) => tsuzumi(r, p_g).expect("preset radii are valid"),
        }
    }

    /// `"sphere"` or `"tsuzumi r=..."`.
    #[must_use]
    pub fn object_name(&self) -> String {
        match self.tsuzumi {
            None => "sphere".into(),
            Some(r) => format!("tsuzumi r={r}"),
        }
    }
}

/// The five figures of the reconstruction (grid N = 40 in the paper).
pub const FIGURES: [Figure; 5] = [
    Figure {
        name: "fig8a",
        tsuzumi: None,
        fixed: (1, 0.0),
        u: (0, -0.10, 0.10),
        v: (2, -0.38, -0.18),
    },
    Figure {
        name: "fig8b",
        tsuzumi: None,
        fixed: (2, -0.24),
        u: (0, -0.10, 0.10),
        v: (1, -0.10, 0.10),
    },
    Figure {
        name: "fig10",
        tsuzumi: Some(0.3),
        fixed: (2, -0.34),
        u: (0, -0.10, 0.10),
        v: (1, -0.15, 0.15),
    },
    Figure {
        name: "fig11",
        tsuzumi: Some(0.2),
        fixed: (2, -0.26),
        u: (0, -0.10, 0.10),
        v: (1, -0.15, 0.15),
    },
    Figure {
        name: "fig12",
        tsuzumi: Some(0.1),
        fixed: (2, -0.22),
        u: (0, -0.10, 0.10),
        v: (1, -0.15, 0.15),
    },
];

impl Figure {
    /// The grid of this figure with `n` points per axis (the paper: 40).
    #[must_use]
    pub fn grid(&self, n: usize) -> crate::diagram::Grid {
        use crate::diagram::{Grid, Plane};
        let plane = match self.fixed.0 {
            0 => Plane::yz(self.fixed.1),
            1 => Plane::xz(self.fixed.1),
            _ => Plane::xy(self.fixed.1),
        };
        Grid {
            plane,
            u_range: (self.u.1, self.u.2),
            v_range: (self.v.1, self.v.2),
            n,
        }
    }

    /// The in-plane axes shown (`["x", "z"]` for the side view, `["x", "y"]` otherwise).
    #[must_use]
    pub fn axes(&self) -> Vec<crate::diagram::FlowAxis> {
        let name = |k: usize| ["x", "y", "z"][k];
        [self.u.0, self.v.0]
            .iter()
            .filter_map(|&k| crate::diagram::FlowAxis::world(name(k)))
            .collect()
    }

    /// The scene: paper hand, torques, friction, this figure's object, nominal orientation.
    #[must_use]
    pub fn scene(&self) -> crate::diagram::Scene {
        crate::diagram::Scene {
            hand: hand(),
            torques: torques().into(),
            object: self.object(Point3::new(0.0, 0.0, -0.25)),
            friction: friction(),
            orientations: vec![Rotation3::identity()],
            envelop: crate::geometry::EnvelopOptions::default(),
            method: crate::wrench::Method::Auto,
            skip_palm_crossing: false,
            torque_tolerance: None,
        }
    }

    /// [`Figure::scene`], validated.
    #[must_use]
    pub fn valid_scene(&self) -> crate::diagram::ValidScene {
        self.scene().validate().expect("the preset scene is valid")
    }
}

/// The figure named `name`.
#[must_use]
pub fn figure(name: &str) -> Option<Figure> {
    FIGURES.iter().find(|f| f.name == name).copied()
}
