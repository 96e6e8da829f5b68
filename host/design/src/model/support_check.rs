//! The supports' slot of a design, checked on its own: every vertex reference a
//! sewn vertex, cable loops of three or more, and every number one the physics can
//! use — finite anchors and plane points, finite positive rest lengths (m) and
//! stiffnesses (N/m), unit plane normals. A failure names the support by kind and
//! index and the field by its `design.json` name.

use super::{Design, ModelError};

/// How far from 1 the length of a plane normal may be: the tolerance the physics
/// model holds its planes to ([`formwork_physics::Model::add_plane`]), so a design
/// that validates also builds.
pub const UNIT_NORMAL_TOLERANCE: f64 = 1e-9;

/// Where in [`super::Supports`] a vertex reference sits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SupportRef {
    /// The attachment of string `string` (index in [`super::Supports::strings`]).
    String {
        /// Index in [`super::Supports::strings`].
        string: usize,
    },
    /// Point `point` of the loop of cable `cable`.
    Cable {
        /// Index in [`super::Supports::cables`].
        cable: usize,
        /// Position in its `vertices`.
        point: usize,
    },
    /// Entry `entry` of the contact region of plane `plane`.
    Plane {
        /// Index in [`super::Supports::planes`].
        plane: usize,
        /// Position in its `contact`.
        entry: usize,
    },
}

impl std::fmt::Display for SupportRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Self::String { string } => write!(f, "string {string} (its attachment)"),
            Self::Cable { cable, point } => write!(f, "cable {cable} (point {point} of its loop)"),
            Self::Plane { plane, entry } => {
                write!(f, "plane {plane} (entry {entry} of its contact region)")
            }
        }
    }
}

/// One support of a design: its kind and its index in that kind's list.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SupportId {
    /// Index in [`super::Supports::strings`].
    String(usize),
    /// Index in [`super::Supports::cables`].
    Cable(usize),
    /// Index in [`super::Supports::planes`].
    Plane(usize),
}

impl std::fmt::Display for SupportId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Self::String(i) => write!(f, "string {i}"),
            Self::Cable(i) => write!(f, "cable {i}"),
            Self::Plane(i) => write!(f, "plane {i}"),
        }
    }
}

/// A numeric field of a support, shown by its `design.json` name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SupportField {
    /// A string's frame anchor, m.
    Anchor,
    /// A plane's point, m.
    Point,
    /// A plane's normal (unit).
    Normal,
    /// A string's or a cable's unloaded length, m.
    RestLength,
    /// A string's or a cable's stiffness EA/ℓ, or a plane's penalty stiffness, N/m.
    Stiffness,
}

impl std::fmt::Display for SupportField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Anchor => "anchor",
            Self::Point => "point",
            Self::Normal => "normal",
            Self::RestLength => "rest_length",
            Self::Stiffness => "stiffness",
        })
    }
}

/// What is wrong with a support's number.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ValueProblem {
    /// The value, or a component of the vector, is NaN or infinite.
    NotFinite,
    /// Zero or negative where only a positive value has a meaning.
    NotPositive {
        /// The value found (in the field's unit).
        value: f64,
    },
    /// A normal whose length is not 1 within [`UNIT_NORMAL_TOLERANCE`].
    NotUnit {
        /// Its length.
        length: f64,
    },
}

impl std::fmt::Display for ValueProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Self::NotFinite => f.write_str("is not finite"),
            Self::NotPositive { value } => write!(f, "is {value}, it must be positive"),
            Self::NotUnit { length } => {
                write!(f, "has length {length}, it must be a unit vector")
            }
        }
    }
}

fn value_error(support: SupportId, field: SupportField, problem: ValueProblem) -> ModelError {
    ModelError::SupportValue {
        support,
        field,
        problem,
    }
}

fn finite(support: SupportId, field: SupportField, v: &[f64; 3]) -> Result<(), ModelError> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(value_error(support, field, ValueProblem::NotFinite))
    }
}

fn positive(support: SupportId, field: SupportField, value: f64) -> Result<(), ModelError> {
    if !value.is_finite() {
        Err(value_error(support, field, ValueProblem::NotFinite))
    } else if value <= 0.0 {
        Err(value_error(
            support,
            field,
            ValueProblem::NotPositive { value },
        ))
    } else {
        Ok(())
    }
}

fn unit(support: SupportId, field: SupportField, v: &[f64; 3]) -> Result<(), ModelError> {
    finite(support, field, v)?;
    let length = v.iter().map(|c| c * c).sum::<f64>().sqrt();
    if (length - 1.0).abs() <= UNIT_NORMAL_TOLERANCE {
        Ok(())
    } else {
        Err(value_error(
            support,
            field,
            ValueProblem::NotUnit { length },
        ))
    }
}

impl Design {
    /// The supports: vertex references in the mesh, loops long enough, numbers usable.
    pub(super) fn validate_supports(&self) -> Result<(), ModelError> {
        use SupportField::{Anchor, Normal, Point, RestLength, Stiffness};
        let vertices = self.mesh.positions.len();
        let check = |support: SupportRef, vertex: usize| {
            if vertex < vertices {
                Ok(())
            } else {
                Err(ModelError::SupportVertex {
                    support,
                    vertex,
                    vertices,
                })
            }
        };
        for (string, s) in self.supports.strings.iter().enumerate() {
            let id = SupportId::String(string);
            finite(id, Anchor, &s.anchor)?;
            check(SupportRef::String { string }, s.vertex)?;
            positive(id, RestLength, s.rest_length)?;
            positive(id, Stiffness, s.stiffness)?;
        }
        for (cable, c) in self.supports.cables.iter().enumerate() {
            if c.vertices.len() < 3 {
                return Err(ModelError::ShortCable {
                    cable,
                    points: c.vertices.len(),
                });
            }
            for (point, &v) in c.vertices.iter().enumerate() {
                check(SupportRef::Cable { cable, point }, v)?;
            }
            let id = SupportId::Cable(cable);
            positive(id, RestLength, c.rest_length)?;
            positive(id, Stiffness, c.stiffness)?;
        }
        for (plane, p) in self.supports.planes.iter().enumerate() {
            let id = SupportId::Plane(plane);
            finite(id, Point, &p.point)?;
            unit(id, Normal, &p.normal)?;
            positive(id, Stiffness, p.stiffness)?;
            for (entry, &v) in p.contact.iter().enumerate() {
                check(SupportRef::Plane { plane, entry }, v)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
