//! Cameras: pinhole (perspective, horizontal field of view) and orthographic, with a box
//! pixel filter (a sample is uniform over the pixel's square and all samples weigh the
//! same).
//!
//! Pixel (column i, row j) covers image coordinates [i, i+1) × [j, j+1), row 0 at the top
//! of the image. The image plane's horizontal axis is `right = normalize(forward × up)`
//! and its vertical axis `true_up = right × forward`, so `up` need only be non-parallel to
//! the view direction.

use sss_kernel::Vec3;

/// A camera ray: origin and unit propagation direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Where the ray starts.
    pub origin: Vec3,
    /// Unit direction.
    pub direction: Vec3,
}

/// The projection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// A pinhole at the camera position; `tan_half_fov = tan(horizontal fov / 2)`.
    Pinhole {
        /// tan of half the horizontal field of view.
        tan_half_fov: f32,
    },
    /// Parallel rays along the view direction from the image plane through the camera
    /// position; `width` is the image's horizontal extent in scene units.
    Orthographic {
        /// Horizontal extent of the image in scene units.
        width: f32,
    },
}

/// A camera with its resolution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Position (the pinhole, or the centre of the orthographic image plane).
    pub position: Vec3,
    /// Unit view direction.
    pub forward: Vec3,
    /// Unit horizontal image axis (to the right of the image).
    pub right: Vec3,
    /// Unit vertical image axis (to the top of the image).
    pub up: Vec3,
    /// Pinhole or orthographic.
    pub projection: Projection,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
}

impl Camera {
    /// A camera looking along `forward` (any length > 0) with `up` not parallel to it.
    /// Returns `None` if the frame is degenerate (zero or parallel vectors, non-finite).
    #[must_use]
    pub fn new(
        position: Vec3,
        forward: Vec3,
        up: Vec3,
        projection: Projection,
        width: u32,
        height: u32,
    ) -> Option<Self> {
        let forward = forward.try_normalize()?;
        let right = forward.cross(up).try_normalize()?;
        let up = right.cross(forward);
        if !position.is_finite() {
            return None;
        }
        Some(Self {
            position,
            forward,
            right,
            up,
            projection,
            width,
            height,
        })
    }

    /// The ray through image position (`px`, `py`) in pixel units (x to the right from the
    /// left edge, y down from the top edge).
    #[must_use]
    pub fn ray(&self, px: f32, py: f32) -> Ray {
        let (w, h) = (self.width as f32, self.height as f32);
        // Normalised image coordinates: u in [-1, 1] across, v in [-h/w, h/w] (square
        // pixels), v up.
        let u = 2.0 * px / w - 1.0;
        let v = (h - 2.0 * py) / w;
        match self.projection {
            Projection::Pinhole { tan_half_fov } => {
                let d =
                    self.forward + self.right * (u * tan_half_fov) + self.up * (v * tan_half_fov);
                Ray {
                    origin: self.position,
                    direction: d.normalize(),
                }
            }
            Projection::Orthographic { width } => {
                let half = 0.5 * width;
                Ray {
                    origin: self.position + self.right * (u * half) + self.up * (v * half),
                    direction: self.forward,
                }
            }
        }
    }

    /// The number of pixels, `width · height`.
    #[must_use]
    pub fn pixels(&self) -> u64 {
        u64::from(self.width) * u64::from(self.height)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orthographic_rays_are_parallel_and_span_the_width() {
        let cam = Camera::new(
            Vec3::new(0.0, 0.0, 10.0),
            Vec3::NEG_Z,
            Vec3::Y,
            Projection::Orthographic { width: 4.0 },
            100,
            50,
        )
        .unwrap();
        let left = cam.ray(0.0, 25.0);
        let right = cam.ray(100.0, 25.0);
        assert_eq!(left.direction, Vec3::NEG_Z);
        assert!((left.origin.x + 2.0).abs() < 1e-6 && (right.origin.x - 2.0).abs() < 1e-6);
        // Row 0 is the top (+y).
        assert!(cam.ray(50.0, 0.0).origin.y > 0.9);
    }

    #[test]
    fn pinhole_centre_ray_is_forward() {
        let cam = Camera::new(
            Vec3::new(0.0, 2.0, 18.0),
            Vec3::new(0.0, -2.0, -18.0),
            Vec3::Y,
            Projection::Pinhole {
                tan_half_fov: (13f32).to_radians().tan(),
            },
            256,
            256,
        )
        .unwrap();
        let r = cam.ray(128.0, 128.0);
        assert!((r.direction - cam.forward).length() < 1e-6);
        assert!(Camera::new(
            Vec3::ZERO,
            Vec3::Y,
            Vec3::Y,
            Projection::Pinhole { tan_half_fov: 1.0 },
            1,
            1
        )
        .is_none());
    }
}
