//! The stability map as an equirectangular image.
//!
//! Pixel (x, y) of a W × H image shows the orientation with azimuth
//! φ = −π + 2π (x + ½)/W (left to right) and polar angle θ = π (y + ½)/H (top row = +z,
//! the model's own up), coloured by the Φ̂ of the nearest lattice sample: a dark-blue →
//! green → yellow ramp for Φ̂ from 0 to 1, near-black where it is unstable (Φ ≤ 0),
//! grey where it is stable but the compactness filter rejected it. Peaks are white crosses,
//! chosen orientations red rings.

use super::sphere::{from_angles, to_angles};
use super::stability_map::StabilityMap;
use rayon::prelude::*;
use std::f64::consts::PI;
use std::path::Path;

/// An 8-bit RGB raster, rows top to bottom.
#[derive(Clone, Debug, PartialEq)]
pub struct RgbImage {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// `width × height × 3` bytes, row-major.
    pub data: Vec<u8>,
}

/// Colour of t ∈ [0, 1] (Φ̂ here, a scaled deviation in the report) on a
/// monotone-lightness ramp, dark blue → green → yellow (piecewise linear, 8-bit RGB).
/// Out-of-range values clamp; NaN, a value that could not be measured, takes the
/// top colour so it is not mistaken for a good one.
pub fn ramp(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 5] = [
        [40.0, 20.0, 90.0],
        [35.0, 85.0, 140.0],
        [30.0, 150.0, 130.0],
        [130.0, 200.0, 70.0],
        [250.0, 230.0, 40.0],
    ];
    let t = if t.is_nan() { 1.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (STOPS.len() - 1) as f64;
    let k = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - k as f64;
    let mut rgb = [0u8; 3];
    for (c, out) in rgb.iter_mut().enumerate() {
        *out = (STOPS[k][c] * (1.0 - f) + STOPS[k + 1][c] * f).round() as u8;
    }
    rgb
}

/// Pixel coordinates of the unit vector `d` in a `width × height` equirectangular image.
pub fn pixel_of(d: &nalgebra::Vector3<f64>, width: u32, height: u32) -> (i64, i64) {
    let (theta, phi) = to_angles(d);
    let x = ((phi + PI) / (2.0 * PI) * width as f64).floor() as i64;
    let y = (theta / PI * height as f64).floor() as i64;
    (x.clamp(0, width as i64 - 1), y.clamp(0, height as i64 - 1))
}

/// Renders `map` with the samples `peaks` marked by crosses and `chosen` by rings.
pub fn render_map(
    map: &StabilityMap,
    width: u32,
    height: u32,
    peaks: &[usize],
    chosen: &[usize],
) -> RgbImage {
    let samples = map.samples();
    let mut data: Vec<u8> = (0..height)
        .into_par_iter()
        .flat_map_iter(|y| {
            let theta = PI * (y as f64 + 0.5) / height as f64;
            (0..width).flat_map(move |x| {
                let phi = -PI + 2.0 * PI * (x as f64 + 0.5) / width as f64;
                let s = &samples[map.sphere().nearest(&from_angles(theta, phi))];
                if s.stability.phi <= 0.0 && map.stable() {
                    [25, 25, 25]
                } else if s.filtered {
                    [150, 150, 150]
                } else {
                    ramp(s.phi_hat)
                }
            })
        })
        .collect();
    let mut put = |x: i64, y: i64, rgb: [u8; 3]| {
        let x = x.rem_euclid(width as i64);
        if (0..height as i64).contains(&y) {
            let at = 3 * (y as usize * width as usize + x as usize);
            data[at..at + 3].copy_from_slice(&rgb);
        }
    };
    let size = (width.min(height) / 60).max(3) as i64;
    for &i in peaks {
        let (x, y) = pixel_of(&samples[i].direction, width, height);
        for k in -size..=size {
            put(x + k, y, [255, 255, 255]);
            put(x, y + k, [255, 255, 255]);
        }
    }
    for &i in chosen {
        let (x, y) = pixel_of(&samples[i].direction, width, height);
        let r = (2 * size) as f64;
        for step in 0..64 {
            let a = step as f64 / 64.0 * 2.0 * PI;
            put(
                x + (r * a.cos()).round() as i64,
                y + (r * a.sin()).round() as i64,
                [230, 30, 30],
            );
        }
    }
    RgbImage {
        width,
        height,
        data,
    }
}

/// Encodes `image` as PNG into `path`, atomically (a temporary file in the same
/// directory, renamed over `path` once complete).
pub fn write_png(image: &RgbImage, path: &Path) -> std::io::Result<()> {
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, image.width, image.height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(std::io::Error::other)?;
        writer
            .write_image_data(&image.data)
            .map_err(std::io::Error::other)?;
        writer.finish().map_err(std::io::Error::other)?;
    }
    formwork_atomic::write_atomic(path, &bytes)
}

#[cfg(test)]
mod tests {
    use super::ramp;

    #[test]
    fn ramp_runs_dark_to_light_and_clamps() {
        let lightness = |c: [u8; 3]| c.iter().map(|&x| x as u32).sum::<u32>();
        let steps: Vec<u32> = (0..=20).map(|i| lightness(ramp(i as f64 / 20.0))).collect();
        assert!(steps.windows(2).all(|w| w[0] <= w[1]), "{steps:?}");
        assert_eq!(ramp(-3.0), ramp(0.0));
        assert_eq!(ramp(7.0), ramp(1.0));
        assert_eq!(ramp(f64::NAN), ramp(1.0));
        assert_eq!(ramp(f64::INFINITY), ramp(1.0));
    }
}
