//! Image metrics on float AO images, and PNG exports. No game engine: `bevy_ao`'s lab re-exports
//! this crate as `bevy_ao_lab::metrics`, and the `ao-metrics` tool builds on it alone.
//!
//! Every metric works on `f32` values in [0, 1] (1 = unoccluded), so errors that 8-bit images
//! would hide stay visible. One line each, `a` the image under test and `b` the reference:
//!
//! | metric | definition | range, best |
//! | --- | --- | --- |
//! | `histogram_correlation` | Pearson correlation of 256-bin histograms (OpenCV `HISTCMP_CORREL`) | -1..1, 1 |
//! | `template_match` | max over shifts of ±2 px of zero-mean normalised cross-correlation (OpenCV `TM_CCOEFF_NORMED`) | -1..1, 1 |
//! | `ssim` | mean SSIM, 11x11 Gaussian window (sigma 1.5), C1 = 0.01², C2 = 0.03² (Wang et al. 2004) | -1..1, 1 |
//! | `mse` | mean of (a - b)² | 0..1, 0 |
//! | `psnr` | 10 log10(1 / mse) in dB (infinite for identical images) | 0..inf, inf |
//! | `rmse` | sqrt(mse) | 0..1, 0 |
//! | `bias` | mean of (a - b): positive = brighter than the reference | -1..1, 0 |
//! | `max_abs_error` | max of abs(a - b) | 0..1, 0 |
//! | `within_0_05` | fraction of pixels with abs(a - b) <= 0.05 | 0..1, 1 |
//! | `sharpness_a`, `sharpness_b` | variance of the 3x3 Laplacian (4-neighbour) of each image | 0..inf |
//!
//! Over time, for a still camera, [`temporal`] has flicker and grain.

pub mod temporal;

use std::path::Path;

/// A single-channel float image, row-major, top row first.
#[derive(Clone, Debug, PartialEq)]
pub struct AoImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height` values.
    pub data: Vec<f32>,
}

/// Why an image could not be read, written or compared.
#[derive(Debug)]
pub enum MetricsError {
    /// The two images differ in size.
    SizeMismatch((u32, u32), (u32, u32)),
    /// The data length does not match width x height.
    BadLength {
        /// Width x height.
        expected: usize,
        /// Values supplied.
        found: usize,
    },
    /// A file could not be read or written.
    Io(std::io::Error),
    /// A PNG could not be decoded or encoded.
    Image(image::ImageError),
}

impl std::fmt::Display for MetricsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::SizeMismatch(a, b) => write!(f, "images differ in size: {a:?} vs {b:?}"),
            Self::BadLength { expected, found } => {
                write!(f, "expected {expected} values, found {found}")
            }
            Self::Io(e) => write!(f, "{e}"),
            Self::Image(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for MetricsError {}

impl From<std::io::Error> for MetricsError {
    fn from(e: std::io::Error) -> Self {
        Self::Io(e)
    }
}

impl From<image::ImageError> for MetricsError {
    fn from(e: image::ImageError) -> Self {
        Self::Image(e)
    }
}

impl AoImage {
    /// An image from values; fails when the length is not `width * height`.
    pub fn new(width: u32, height: u32, data: Vec<f32>) -> Result<Self, MetricsError> {
        let expected = width as usize * height as usize;
        if data.len() != expected {
            return Err(MetricsError::BadLength {
                expected,
                found: data.len(),
            });
        }
        Ok(Self {
            width,
            height,
            data,
        })
    }

    fn at(&self, x: i32, y: i32) -> f32 {
        let x = x.clamp(0, self.width as i32 - 1) as usize;
        let y = y.clamp(0, self.height as i32 - 1) as usize;
        self.data[y * self.width as usize + x]
    }

    /// Reads a greyscale PNG (8 or 16 bit; colour is converted to luma), values scaled to [0, 1].
    pub fn read_png(path: impl AsRef<Path>) -> Result<Self, MetricsError> {
        let image = image::open(path)?.into_luma16();
        let (width, height) = image.dimensions();
        let data = image
            .into_raw()
            .into_iter()
            .map(|v| v as f32 / 65535.0)
            .collect();
        Self::new(width, height, data)
    }

    /// Reads raw little-endian `f32` values of a `width` x `height` image.
    pub fn read_raw_f32(
        path: impl AsRef<Path>,
        width: u32,
        height: u32,
    ) -> Result<Self, MetricsError> {
        let bytes = std::fs::read(path)?;
        let data = bytes
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        Self::new(width, height, data)
    }

    /// Writes the image as a 16-bit greyscale PNG (values clamped to [0, 1]).
    pub fn write_png16(&self, path: impl AsRef<Path>) -> Result<(), MetricsError> {
        let data: Vec<u16> = self
            .data
            .iter()
            .map(|v| (v.clamp(0.0, 1.0) * 65535.0).round() as u16)
            .collect();
        image::ImageBuffer::<image::Luma<u16>, _>::from_raw(self.width, self.height, data)
            .expect("length checked at construction")
            .save(path)?;
        Ok(())
    }
}

/// Writes a false-colour map of `a - b`: white where equal, red where `a` is brighter
/// (less occluded) than `b`, blue where darker, full colour at an error of `scale`.
pub fn write_error_map(
    a: &AoImage,
    b: &AoImage,
    scale: f32,
    path: impl AsRef<Path>,
) -> Result<(), MetricsError> {
    write_masked_error_map(a, b, None, scale, path)
}

/// [`write_error_map`] with the pixels outside `scored` (where given) in mid grey.
pub fn write_masked_error_map(
    a: &AoImage,
    b: &AoImage,
    scored: Option<&[bool]>,
    scale: f32,
    path: impl AsRef<Path>,
) -> Result<(), MetricsError> {
    check_sizes(a, b)?;
    let scale = if scale > 0.0 { scale } else { 1.0 };
    let pixels: Vec<u8> = a
        .data
        .iter()
        .zip(&b.data)
        .enumerate()
        .flat_map(|(i, (x, y))| {
            if scored.is_some_and(|m| !m.get(i).copied().unwrap_or(false)) {
                return [128, 128, 128];
            }
            let e = ((x - y) / scale).clamp(-1.0, 1.0);
            let fade = (255.0 * (1.0 - e.abs())).round() as u8;
            if e >= 0.0 {
                [255, fade, fade]
            } else {
                [fade, fade, 255]
            }
        })
        .collect();
    image::save_buffer(
        path,
        &pixels,
        a.width,
        a.height,
        image::ExtendedColorType::Rgb8,
    )?;
    Ok(())
}

fn check_sizes(a: &AoImage, b: &AoImage) -> Result<(), MetricsError> {
    if (a.width, a.height) != (b.width, b.height) {
        return Err(MetricsError::SizeMismatch(
            (a.width, a.height),
            (b.width, b.height),
        ));
    }
    Ok(())
}

/// All metrics of one comparison (definitions in the module table).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics {
    /// Pearson correlation of the two 256-bin histograms.
    pub histogram_correlation: f64,
    /// Best zero-mean normalised cross-correlation over shifts of up to 2 pixels.
    pub template_match: f64,
    /// Mean SSIM.
    pub ssim: f64,
    /// Mean squared error.
    pub mse: f64,
    /// Peak signal-to-noise ratio in dB (infinite for identical images).
    pub psnr: f64,
    /// Root mean squared error.
    pub rmse: f64,
    /// Mean of a - b.
    pub bias: f64,
    /// Largest absolute difference.
    pub max_abs_error: f64,
    /// Share of pixels within 0.05 of the reference.
    pub within_0_05: f64,
    /// Variance of the Laplacian of the image under test.
    pub sharpness_a: f64,
    /// Variance of the Laplacian of the reference.
    pub sharpness_b: f64,
}

impl Metrics {
    /// Names and values, in the module table's order.
    pub fn named(&self) -> [(&'static str, f64); 11] {
        [
            ("histogram_correlation", self.histogram_correlation),
            ("template_match", self.template_match),
            ("ssim", self.ssim),
            ("mse", self.mse),
            ("psnr", self.psnr),
            ("rmse", self.rmse),
            ("bias", self.bias),
            ("max_abs_error", self.max_abs_error),
            ("within_0_05", self.within_0_05),
            ("sharpness_a", self.sharpness_a),
            ("sharpness_b", self.sharpness_b),
        ]
    }
}

/// Compares `a` (under test) with `b` (reference).
pub fn compare(a: &AoImage, b: &AoImage) -> Result<Metrics, MetricsError> {
    check_sizes(a, b)?;
    let n = a.data.len() as f64;
    let differences = a.data.iter().zip(&b.data).map(|(x, y)| f64::from(x - y));
    let mse = differences.clone().map(|d| d * d).sum::<f64>() / n;
    Ok(Metrics {
        histogram_correlation: histogram_correlation(a, b),
        template_match: template_match(a, b, 2),
        ssim: ssim(a, b),
        mse,
        psnr: if mse > 0.0 {
            10.0 * (1.0 / mse).log10()
        } else {
            f64::INFINITY
        },
        rmse: mse.sqrt(),
        bias: differences.clone().sum::<f64>() / n,
        max_abs_error: differences.clone().map(f64::abs).fold(0.0, f64::max),
        within_0_05: differences.filter(|d| d.abs() <= 0.05 + 1e-9).count() as f64 / n,
        sharpness_a: laplacian_variance(a),
        sharpness_b: laplacian_variance(b),
    })
}

/// The reference visibility below which a pixel counts as occluded.
pub const OCCLUDED_BELOW: f32 = 0.9;
/// The reference visibility from which a pixel counts as open.
pub const OPEN_FROM: f32 = 0.98;

/// Errors where they matter, on the scored pixels only (sky and pixels where the reference and
/// the rasteriser see different surfaces are masked out). `a` is under test, `b` the reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceMetrics {
    /// Pixels scored.
    pub pixels: usize,
    /// RMSE over the scored pixels.
    pub rmse_surface: f64,
    /// RMSE where the reference is below [`OCCLUDED_BELOW`] (NaN when no pixel is).
    pub rmse_occluded: f64,
    /// Mean of a - b where the reference is below [`OCCLUDED_BELOW`]: negative = too dark.
    pub bias_occluded: f64,
    /// Share of the scored pixels that are occluded.
    pub occluded_share: f64,
    /// Mean of 1 - a where the reference is at least [`OPEN_FROM`]: darkening of open surfaces.
    pub false_occlusion: f64,
    /// `1 - MSE / MSE of "no AO" (a = 1)`: 1 is perfect, 0 is no better than no AO, negative is
    /// worse; NaN when the reference is 1 on every scored pixel.
    pub skill: f64,
}

impl SurfaceMetrics {
    /// Names and values, as in the report's columns.
    pub fn named(&self) -> [(&'static str, f64); 6] {
        [
            ("rmse_surface", self.rmse_surface),
            ("rmse_occluded", self.rmse_occluded),
            ("bias_occluded", self.bias_occluded),
            ("false_occlusion", self.false_occlusion),
            ("skill", self.skill),
            ("occluded_share", self.occluded_share),
        ]
    }
}

/// Compares `a` with the reference `b` on the pixels where `scored` is true.
pub fn compare_surface(
    a: &AoImage,
    b: &AoImage,
    scored: &[bool],
) -> Result<SurfaceMetrics, MetricsError> {
    check_sizes(a, b)?;
    if scored.len() != a.data.len() {
        return Err(MetricsError::SizeMismatch(
            (a.width, a.height),
            (scored.len() as u32, 1),
        ));
    }
    let mut n = 0usize;
    let (mut squared, mut squared_no_ao) = (0.0f64, 0.0f64);
    let (mut occluded, mut occluded_squared, mut occluded_sum) = (0usize, 0.0f64, 0.0f64);
    let (mut open, mut open_darkening) = (0usize, 0.0f64);
    for ((&x, &y), _) in a.data.iter().zip(&b.data).zip(scored).filter(|(_, m)| **m) {
        let d = f64::from(x) - f64::from(y);
        n += 1;
        squared += d * d;
        squared_no_ao += (1.0 - f64::from(y)).powi(2);
        if y < OCCLUDED_BELOW {
            occluded += 1;
            occluded_squared += d * d;
            occluded_sum += d;
        }
        if y >= OPEN_FROM {
            open += 1;
            open_darkening += 1.0 - f64::from(x);
        }
    }
    let mean = |sum: f64, count: usize| {
        if count > 0 {
            sum / count as f64
        } else {
            f64::NAN
        }
    };
    Ok(SurfaceMetrics {
        pixels: n,
        rmse_surface: mean(squared, n).sqrt(),
        rmse_occluded: mean(occluded_squared, occluded).sqrt(),
        bias_occluded: mean(occluded_sum, occluded),
        occluded_share: mean(occluded as f64, n),
        false_occlusion: mean(open_darkening, open),
        skill: if squared_no_ao > 0.0 {
            1.0 - squared / squared_no_ao
        } else {
            f64::NAN
        },
    })
}

fn pearson(x: impl Iterator<Item = (f64, f64)> + Clone) -> f64 {
    let n = x.clone().count() as f64;
    let (sum_a, sum_b) = x
        .clone()
        .fold((0.0, 0.0), |(sa, sb), (a, b)| (sa + a, sb + b));
    let (mean_a, mean_b) = (sum_a / n, sum_b / n);
    let (mut cov, mut var_a, mut var_b) = (0.0, 0.0, 0.0);
    for (a, b) in x {
        cov += (a - mean_a) * (b - mean_b);
        var_a += (a - mean_a).powi(2);
        var_b += (b - mean_b).powi(2);
    }
    if var_a == 0.0 && var_b == 0.0 {
        // Two constant signals: equal ones correlate perfectly.
        return if mean_a == mean_b { 1.0 } else { 0.0 };
    }
    if var_a == 0.0 || var_b == 0.0 {
        return 0.0;
    }
    cov / (var_a * var_b).sqrt()
}

/// Pearson correlation of 256-bin histograms over [0, 1].
pub fn histogram_correlation(a: &AoImage, b: &AoImage) -> f64 {
    let histogram = |image: &AoImage| {
        let mut bins = [0.0f64; 256];
        for v in &image.data {
            bins[((v.clamp(0.0, 1.0) * 255.0).round()) as usize] += 1.0;
        }
        bins
    };
    let (ha, hb) = (histogram(a), histogram(b));
    pearson(ha.iter().copied().zip(hb.iter().copied()))
}

/// Maximum over integer shifts up to `max_shift` pixels of the zero-mean normalised
/// cross-correlation of the overlapping parts of `a` and `b`.
pub fn template_match(a: &AoImage, b: &AoImage, max_shift: i32) -> f64 {
    let (w, h) = (a.width as i32, a.height as i32);
    let mut best = f64::NEG_INFINITY;
    for dy in -max_shift..=max_shift {
        for dx in -max_shift..=max_shift {
            let (x0, x1) = (dx.max(0), (w + dx).min(w));
            let (y0, y1) = (dy.max(0), (h + dy).min(h));
            if x1 <= x0 || y1 <= y0 {
                continue;
            }
            let pairs = (y0..y1).flat_map(|y| {
                (x0..x1).map(move |x| (f64::from(a.at(x, y)), f64::from(b.at(x - dx, y - dy))))
            });
            best = best.max(pearson(pairs));
        }
    }
    best
}

/// Separable Gaussian blur with clamped edges.
fn gaussian_blur(data: &[f64], width: usize, height: usize, kernel: &[f64]) -> Vec<f64> {
    let radius = (kernel.len() / 2) as isize;
    let pass = |input: &[f64], horizontal: bool| -> Vec<f64> {
        (0..height)
            .flat_map(|y| (0..width).map(move |x| (x, y)))
            .map(|(x, y)| {
                kernel
                    .iter()
                    .enumerate()
                    .map(|(k, weight)| {
                        let offset = k as isize - radius;
                        let (sx, sy) = if horizontal {
                            (
                                (x as isize + offset).clamp(0, width as isize - 1) as usize,
                                y,
                            )
                        } else {
                            (
                                x,
                                (y as isize + offset).clamp(0, height as isize - 1) as usize,
                            )
                        };
                        weight * input[sy * width + sx]
                    })
                    .sum()
            })
            .collect()
    };
    pass(&pass(data, true), false)
}

/// Mean SSIM with an 11x11 Gaussian window (sigma 1.5), dynamic range 1.
pub fn ssim(a: &AoImage, b: &AoImage) -> f64 {
    let (w, h) = (a.width as usize, a.height as usize);
    let kernel: Vec<f64> = {
        let raw: Vec<f64> = (-5..=5)
            .map(|i: i32| (-(i * i) as f64 / (2.0 * 1.5 * 1.5)).exp())
            .collect();
        let sum: f64 = raw.iter().sum();
        raw.into_iter().map(|v| v / sum).collect()
    };
    let x: Vec<f64> = a.data.iter().map(|&v| f64::from(v)).collect();
    let y: Vec<f64> = b.data.iter().map(|&v| f64::from(v)).collect();
    let product = |p: &[f64], q: &[f64]| p.iter().zip(q).map(|(a, b)| a * b).collect::<Vec<_>>();
    let mu_x = gaussian_blur(&x, w, h, &kernel);
    let mu_y = gaussian_blur(&y, w, h, &kernel);
    let xx = gaussian_blur(&product(&x, &x), w, h, &kernel);
    let yy = gaussian_blur(&product(&y, &y), w, h, &kernel);
    let xy = gaussian_blur(&product(&x, &y), w, h, &kernel);
    let (c1, c2) = (0.01f64.powi(2), 0.03f64.powi(2));
    let total: f64 = (0..w * h)
        .map(|i| {
            let (mx, my) = (mu_x[i], mu_y[i]);
            let var_x = xx[i] - mx * mx;
            let var_y = yy[i] - my * my;
            let cov = xy[i] - mx * my;
            ((2.0 * mx * my + c1) * (2.0 * cov + c2))
                / ((mx * mx + my * my + c1) * (var_x + var_y + c2))
        })
        .sum();
    total / (w * h) as f64
}

/// Variance of the 4-neighbour Laplacian over interior pixels (0 for images under 3x3).
pub fn laplacian_variance(image: &AoImage) -> f64 {
    let (w, h) = (image.width as i32, image.height as i32);
    if w < 3 || h < 3 {
        return 0.0;
    }
    let values: Vec<f64> = (1..h - 1)
        .flat_map(|y| (1..w - 1).map(move |x| (x, y)))
        .map(|(x, y)| {
            f64::from(
                image.at(x - 1, y) + image.at(x + 1, y) + image.at(x, y - 1) + image.at(x, y + 1)
                    - 4.0 * image.at(x, y),
            )
        })
        .collect();
    let mean = values.iter().sum::<f64>() / values.len() as f64;
    values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / values.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SplitMix64 (Steele et al. 2014): reproducible noise for the tests.
    struct SplitMix64(u64);

    impl SplitMix64 {
        fn new(seed: u64) -> Self {
            Self(seed)
        }

        fn next_f32(&mut self) -> f32 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
        }
    }

    /// A smooth 64x64 test pattern in [0.2, 0.8] with structure at several scales.
    fn pattern() -> AoImage {
        let data = (0..64 * 64)
            .map(|i| {
                let (x, y) = ((i % 64) as f32, (i / 64) as f32);
                0.5 + 0.2 * (x * 0.2).sin() * (y * 0.15).cos() + 0.1 * ((x + y) * 0.05).sin()
            })
            .collect();
        AoImage::new(64, 64, data).unwrap()
    }

    fn map(image: &AoImage, mut f: impl FnMut(f32) -> f32) -> AoImage {
        AoImage::new(
            image.width,
            image.height,
            image.data.iter().map(|&v| f(v)).collect(),
        )
        .unwrap()
    }

    #[test]
    fn identical_images_are_perfect() {
        let a = pattern();
        let m = compare(&a, &a).unwrap();
        assert_eq!(
            (m.mse, m.rmse, m.bias, m.max_abs_error),
            (0.0, 0.0, 0.0, 0.0)
        );
        assert_eq!(m.psnr, f64::INFINITY);
        assert!((m.ssim - 1.0).abs() < 1e-9 && (m.histogram_correlation - 1.0).abs() < 1e-9);
        assert!((m.template_match - 1.0).abs() < 1e-9);
        assert_eq!(m.within_0_05, 1.0);
        assert_eq!(m.sharpness_a, m.sharpness_b);
    }

    #[test]
    fn a_constant_offset_shows_as_bias_not_as_structure() {
        let a = pattern();
        let b = map(&a, |v| v - 0.1);
        let m = compare(&a, &b).unwrap();
        assert!((m.bias - 0.1).abs() < 1e-6 && (m.rmse - 0.1).abs() < 1e-6);
        assert!((m.mse - 0.01).abs() < 1e-6 && (m.psnr - 20.0).abs() < 1e-4);
        assert!(
            (m.template_match - 1.0).abs() < 1e-6,
            "correlation ignores offsets"
        );
        assert!(
            (m.sharpness_a - m.sharpness_b).abs() < 1e-9,
            "offsets keep sharpness"
        );
        assert_eq!(m.within_0_05, 0.0);
        // SSIM's luminance term sees the offset: (2 mu_a mu_b + C1) / (mu_a^2 + mu_b^2 + C1)
        // at means 0.5 and 0.4 is 0.976.
        assert!(m.ssim < 0.99 && m.ssim > 0.95, "ssim {}", m.ssim);
    }

    #[test]
    fn an_inverted_image_anticorrelates() {
        let a = pattern();
        let inverted = map(&a, |v| 1.0 - v);
        let m = compare(&a, &inverted).unwrap();
        // Exactly -1 without shifts; the best of the +-2 px shifts is less negative.
        assert!((template_match(&a, &inverted, 0) + 1.0).abs() < 1e-6);
        assert!(m.template_match < -0.5, "{}", m.template_match);
        assert!(m.ssim < 0.0, "ssim {}", m.ssim);
    }

    #[test]
    fn noise_of_known_variance_gives_that_mse() {
        // Uniform noise on [-0.1, 0.1] has variance 0.01 / 3; over 4096 pixels the sample
        // variance's standard error is about 0.0033 * sqrt(0.8 / 4096) = 4.7e-5: allow 3e-4.
        let a = pattern();
        let mut rng = SplitMix64::new(7);
        let b = map(&a, |v| v + (rng.next_f32() * 2.0 - 1.0) * 0.1);
        let m = compare(&b, &a).unwrap();
        assert!((m.mse - 0.01 / 3.0).abs() < 3e-4, "mse {}", m.mse);
        assert!(m.bias.abs() < 0.005 && m.max_abs_error <= 0.1 + 1e-6);
        assert!(m.sharpness_a > 10.0 * m.sharpness_b, "noise is sharp");
    }

    #[test]
    fn a_blurred_copy_loses_sharpness_but_keeps_its_mean() {
        let mut rng = SplitMix64::new(3);
        let sharp = AoImage::new(64, 64, (0..4096).map(|_| rng.next_f32()).collect()).unwrap();
        let w = 64usize;
        let blurred = AoImage::new(
            64,
            64,
            (0..4096)
                .map(|i| {
                    let (x, y) = ((i % w) as i32, (i / w) as i32);
                    let mut sum = 0.0;
                    for dy in -1..=1 {
                        for dx in -1..=1 {
                            sum += sharp.at(x + dx, y + dy);
                        }
                    }
                    sum / 9.0
                })
                .collect(),
        )
        .unwrap();
        let m = compare(&blurred, &sharp).unwrap();
        assert!(
            m.sharpness_a < 0.2 * m.sharpness_b,
            "{} vs {}",
            m.sharpness_a,
            m.sharpness_b
        );
        assert!(m.bias.abs() < 0.01, "a box blur keeps the mean: {}", m.bias);
        assert!(
            m.ssim < 0.5,
            "blurring white noise destroys its structure: {}",
            m.ssim
        );
    }

    #[test]
    fn size_mismatches_and_bad_lengths_are_errors() {
        assert!(AoImage::new(2, 2, vec![0.0; 3]).is_err());
        let a = AoImage::new(2, 2, vec![0.0; 4]).unwrap();
        let b = AoImage::new(1, 4, vec![0.0; 4]).unwrap();
        assert!(matches!(
            compare(&a, &b),
            Err(MetricsError::SizeMismatch(..))
        ));
    }

    #[test]
    fn png16_round_trips_within_half_a_step() {
        let a = pattern();
        let path = std::env::temp_dir().join(format!("bevy_ao_metrics_{}.png", std::process::id()));
        a.write_png16(&path).unwrap();
        let b = AoImage::read_png(&path).unwrap();
        std::fs::remove_file(&path).ok();
        let m = compare(&a, &b).unwrap();
        assert!(
            m.max_abs_error <= 0.5 / 65535.0 + 1e-7,
            "{}",
            m.max_abs_error
        );
    }

    /// Hand-computed values on a 4-pixel image: reference [0.5, 0.8, 1.0, 0.3 (masked)],
    /// under test [0.6, 0.8, 0.9, 1.0]. Scored: 3 pixels; occluded (< 0.9): the first two with
    /// errors +0.1 and 0; open (>= 0.98): the third, darkened by 0.1. MSE = 0.02 / 3; no AO's
    /// MSE = (0.25 + 0.04 + 0) / 3, so skill = 1 - 0.02 / 0.29. A metric that scored the masked
    /// pixel, or counted open pixels as occluded, fails.
    #[test]
    fn surface_metrics_score_only_unmasked_pixels_where_occlusion_is() {
        let a = AoImage::new(4, 1, vec![0.6, 0.8, 0.9, 1.0]).unwrap();
        let b = AoImage::new(4, 1, vec![0.5, 0.8, 1.0, 0.3]).unwrap();
        let m = compare_surface(&a, &b, &[true, true, true, false]).unwrap();
        let close = |x: f64, y: f64| (x - y).abs() < 1e-6;
        assert_eq!(m.pixels, 3);
        assert!(close(m.rmse_surface, (0.02f64 / 3.0).sqrt()), "{m:?}");
        assert!(close(m.rmse_occluded, (0.01f64 / 2.0).sqrt()), "{m:?}");
        assert!(close(m.bias_occluded, 0.05), "{m:?}");
        assert!(close(m.false_occlusion, 0.1), "{m:?}");
        assert!(close(m.skill, 1.0 - 0.02 / 0.29), "{m:?}");
        assert!(close(m.occluded_share, 2.0 / 3.0), "{m:?}");
        // No AO scores exactly 0 skill and no false occlusion; a perfect image 1.
        let ones = AoImage::new(4, 1, vec![1.0; 4]).unwrap();
        let no_ao = compare_surface(&ones, &b, &[true; 4]).unwrap();
        assert!(close(no_ao.skill, 0.0) && close(no_ao.false_occlusion, 0.0));
        assert!(close(
            compare_surface(&b, &b, &[true; 4]).unwrap().skill,
            1.0
        ));
    }
}
