//! Cameras: look-at with a perspective (vertical field of view) or an
//! orthographic (view height) projection.

use crate::math::{cross, dot, norm, sub, up, V3};

/// How view space is projected onto the image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Pinhole camera; `fov_y_degrees` is the full vertical field of view
    /// (0 < fov < 180).
    Perspective {
        /// Vertical field of view in degrees.
        fov_y_degrees: f32,
    },
    /// Parallel projection; `height` is the world-space height the image
    /// covers (its width follows from the image's aspect ratio).
    Orthographic {
        /// World-space height of the view.
        height: f32,
    },
}

/// A look-at camera. View space is right-handed: `x` right, `y` up, the
/// camera looks down `−z`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Camera position (for an orthographic camera, only its direction to
    /// `target` and its distance for the near plane matter).
    pub eye: [f32; 3],
    /// The point the camera looks at.
    pub target: [f32; 3],
    /// Approximate up direction (must not be parallel to `target − eye`).
    pub up: [f32; 3],
    /// Perspective or orthographic.
    pub projection: Projection,
    /// Near clipping distance along the view direction (> 0 for perspective;
    /// geometry closer than this is clipped).
    pub near: f32,
}

impl Camera {
    /// A perspective camera at `eye` looking at `target`.
    pub fn perspective(eye: [f32; 3], target: [f32; 3], up: [f32; 3], fov_y_degrees: f32) -> Camera {
        Camera { eye, target, up, projection: Projection::Perspective { fov_y_degrees }, near: 1e-3 }
    }

    /// An orthographic camera at `eye` looking at `target`, covering a view
    /// `height` world units tall.
    pub fn orthographic(eye: [f32; 3], target: [f32; 3], up: [f32; 3], height: f32) -> Camera {
        Camera { eye, target, up, projection: Projection::Orthographic { height }, near: 1e-3 }
    }

    /// `(right, up, back)` unit axes of view space, in world coordinates.
    pub(crate) fn axes(&self) -> (V3, V3, V3) {
        let f = norm(sub(up(self.target), up(self.eye)));
        let r = norm(cross(f, up(self.up)));
        let u = cross(r, f);
        (r, u, [-f[0], -f[1], -f[2]])
    }

    /// World point → view space.
    pub(crate) fn to_view(&self, axes: &(V3, V3, V3), p: V3) -> V3 {
        let d = sub(p, up(self.eye));
        [dot(d, axes.0), dot(d, axes.1), dot(d, axes.2)]
    }

    /// Unit direction from world point `p` towards the camera (for an
    /// orthographic camera, the same for every point: `eye − target`).
    pub fn view_direction(&self, p: [f32; 3]) -> [f32; 3] {
        let d = match self.projection {
            Projection::Perspective { .. } => sub(up(self.eye), up(p)),
            Projection::Orthographic { .. } => sub(up(self.eye), up(self.target)),
        };
        norm(d).map(|x| x as f32)
    }

    pub(crate) fn check(&self) -> Result<(), String> {
        if !self.eye.iter().chain(&self.target).chain(&self.up).all(|c| c.is_finite()) {
            return Err(format!("camera: eye {:?}, target {:?} and up {:?} must be finite", self.eye, self.target, self.up));
        }
        if let Projection::Perspective { fov_y_degrees: f } = self.projection {
            if !(f > 0.0 && f < 180.0) {
                return Err(format!("camera: field of view must be in (0, 180) degrees, got {f}"));
            }
        }
        let (r, _, b) = self.axes();
        if dot(r, r) == 0.0 || dot(b, b) == 0.0 {
            return Err("camera: eye equals target, or up is parallel to the view direction".into());
        }
        match self.projection {
            Projection::Perspective { fov_y_degrees: f } if !(f > 0.0 && f < 180.0) => {
                Err(format!("camera: field of view must be in (0, 180) degrees, got {f}"))
            }
            Projection::Orthographic { height: h } if !(h > 0.0 && h.is_finite()) => {
                Err(format!("camera: orthographic height must be positive, got {h}"))
            }
            _ if matches!(self.projection, Projection::Perspective { .. }) && !(self.near > 0.0) => {
                Err(format!("camera: near distance must be positive, got {}", self.near))
            }
            _ => Ok(()),
        }
    }
}
