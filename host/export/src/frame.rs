//! The rig frame the shapes are shown in (the report's 3-D view and height
//! plot, predicted.glb): origin o and unit axes x, y = z × x and z = d, the
//! hanging direction, in design coordinates, so z is up during the cast.

use formwork_rig::plan::RigPlan;
use nalgebra::{Point3, Vector3};

/// Origin and axes of the rig frame, design frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeFrame {
    /// Rig origin, design frame, m.
    pub origin: Point3<f64>,
    /// Rig x axis, design frame (unit).
    pub x: Vector3<f64>,
    /// Rig y axis = z × x, design frame (unit).
    pub y: Vector3<f64>,
    /// Rig z axis: the hanging direction d, design frame (unit).
    pub z: Vector3<f64>,
}

impl ShapeFrame {
    /// The frame hanging along `up` (design frame; need not be unit) from
    /// `origin`: x the design's x (or y, when `up` is along x) made orthogonal
    /// to `up`, the rule the rig plan's frame follows.
    pub fn from_up(origin: Point3<f64>, up: Vector3<f64>) -> Self {
        let z = up.try_normalize(0.0).unwrap_or_else(Vector3::z);
        let x = super::plan::rig_x_axis(&z);
        Self {
            origin,
            x,
            y: z.cross(&x),
            z,
        }
    }

    /// The design frame itself (no orientation chosen).
    pub fn design() -> Self {
        Self {
            origin: Point3::origin(),
            x: Vector3::x(),
            y: Vector3::y(),
            z: Vector3::z(),
        }
    }

    /// The frame of an export: the rig plan's when there is one, else the one
    /// hanging along the chosen direction `up` from the design origin, else
    /// the design frame.
    pub fn of(plan: Option<&RigPlan>, up: Option<[f64; 3]>) -> Self {
        match (plan, up) {
            (Some(plan), _) => {
                let f = &plan.frame;
                let z = Vector3::from(f.d);
                let x = Vector3::from(f.x_axis);
                Self {
                    origin: Point3::from(f.origin_design_m),
                    x,
                    y: z.cross(&x),
                    z,
                }
            }
            (None, Some(up)) => Self::from_up(Point3::origin(), Vector3::from(up)),
            (None, None) => Self::design(),
        }
    }

    /// Point `p` (design frame, m) in rig coordinates, m.
    pub fn point(&self, p: &Point3<f64>) -> [f64; 3] {
        self.direction(&(p - self.origin))
    }

    /// Direction `v` (design frame) in rig axes.
    pub fn direction(&self, v: &Vector3<f64>) -> [f64; 3] {
        [v.dot(&self.x), v.dot(&self.y), v.dot(&self.z)]
    }
}
