//! Flat walls: the bed (y = 0) and the two side walls (z = 0, z = W) of the paper's flume.
//! A wall touches a particle with the same contact law as a particle pair, with the wall's
//! material and an infinite radius and mass (d_j → ∞ in eq. 13).

use crate::Vec3;

/// An infinite flat wall through `origin` whose unit `normal` points into the domain.
#[derive(Clone, Debug, PartialEq)]
pub struct Wall {
    /// A name for messages ("bed", "side z=0").
    pub name: String,
    /// A point of the wall plane, m.
    pub origin: Vec3,
    /// Unit normal pointing into the domain.
    pub normal: Vec3,
}

impl Wall {
    /// The bed wall y = 0, facing up.
    pub fn bed() -> Self {
        Wall {
            name: "bed y=0".into(),
            origin: Vec3::zeros(),
            normal: Vec3::y(),
        }
    }

    /// The side walls z = 0 and z = `width`, facing each other.
    pub fn sides(width: f64) -> [Self; 2] {
        [
            Wall {
                name: "side z=0".into(),
                origin: Vec3::zeros(),
                normal: Vec3::z(),
            },
            Wall {
                name: format!("side z={width}"),
                origin: Vec3::new(0.0, 0.0, width),
                normal: -Vec3::z(),
            },
        ]
    }

    /// The signed distance of `point` from the wall, positive inside the domain, m.
    #[inline]
    pub fn distance(&self, point: &Vec3) -> f64 {
        (point - self.origin).dot(&self.normal)
    }
}
