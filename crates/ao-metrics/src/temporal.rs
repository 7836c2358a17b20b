//! Metrics of an image over time, for a still camera: what per-frame skill cannot see.
//!
//! | metric | definition | range, best |
//! | --- | --- | --- |
//! | [`flicker`] | RMS over the scored pixels and every pair of consecutive frames of `f[t+1] - f[t]` | 0..1, 0 |
//! | [`grain`] | RMS over the scored pixels of the high-pass part of the error `e = a - b`: `e` minus its mean over the pixel's scored 3x3 neighbourhood | 0..1, 0 |
//!
//! Flicker is what a player sees boil: unbiased noise that moves every frame scores well on
//! per-frame error against a reference but flickers. Grain is a static pattern that is left when
//! the frames converge: its low-frequency error (a bias, a gradient) is taken out, so it counts
//! only what varies from pixel to pixel. Of white noise of deviation `s`, grain is
//! `s sqrt(8 / 9)` in the image's interior (the 3x3 mean keeps a ninth of each pixel's own
//! noise); the reference's own Monte Carlo noise adds to every configuration's grain in
//! quadrature, so grains compare only against one reference.

use crate::{AoImage, MetricsError, check_sizes};

/// RMS frame-to-frame change over the scored pixels of a sequence of frames of one size; 0 for
/// fewer than two frames or no scored pixel.
pub fn flicker(frames: &[AoImage], scored: &[bool]) -> Result<f64, MetricsError> {
    let Some(first) = frames.first() else {
        return Ok(0.0);
    };
    check_mask(first, scored)?;
    let (mut squared, mut count) = (0.0f64, 0usize);
    for pair in frames.windows(2) {
        check_sizes(&pair[0], &pair[1])?;
        let changes = pair[0].data.iter().zip(&pair[1].data).zip(scored);
        for ((&before, &after), _) in changes.filter(|(_, scored)| **scored) {
            squared += (f64::from(after) - f64::from(before)).powi(2);
            count += 1;
        }
    }
    Ok(match count {
        0 => 0.0,
        _ => (squared / count as f64).sqrt(),
    })
}

/// RMS over the scored pixels of the high-pass part of `a - b` (`a` the converged image, `b`
/// the reference): each pixel's error minus the mean error of the scored pixels of its 3x3
/// neighbourhood (itself included; image borders and unscored pixels left out, so a silhouette
/// the reference sees differently adds nothing). 0 when no pixel is scored.
pub fn grain(a: &AoImage, b: &AoImage, scored: &[bool]) -> Result<f64, MetricsError> {
    check_sizes(a, b)?;
    check_mask(a, scored)?;
    let (width, height) = (a.width as usize, a.height as usize);
    let error = |i: usize| f64::from(a.data[i]) - f64::from(b.data[i]);
    let (mut squared, mut count) = (0.0f64, 0usize);
    for y in 0..height {
        for x in 0..width {
            let i = y * width + x;
            if !scored[i] {
                continue;
            }
            let (mut sum, mut neighbours) = (0.0f64, 0usize);
            for ny in y.saturating_sub(1)..(y + 2).min(height) {
                for nx in x.saturating_sub(1)..(x + 2).min(width) {
                    let j = ny * width + nx;
                    if scored[j] {
                        sum += error(j);
                        neighbours += 1;
                    }
                }
            }
            squared += (error(i) - sum / neighbours as f64).powi(2);
            count += 1;
        }
    }
    Ok(match count {
        0 => 0.0,
        _ => (squared / count as f64).sqrt(),
    })
}

fn check_mask(image: &AoImage, scored: &[bool]) -> Result<(), MetricsError> {
    if scored.len() != image.data.len() {
        return Err(MetricsError::BadLength {
            expected: image.data.len(),
            found: scored.len(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(width: u32, height: u32, value: impl Fn(u32, u32) -> f32) -> AoImage {
        let data = (0..height)
            .flat_map(|y| (0..width).map(move |x| (x, y)))
            .map(|(x, y)| value(x, y))
            .collect();
        AoImage::new(width, height, data).unwrap()
    }

    /// A frame's change is counted over scored pixels only, each pair of consecutive frames
    /// once: scored pixels stepping through 0.5, 0.6, 0.6, 0.9, 0.9, 0.5 change by 0.1, 0, 0.3,
    /// 0 and -0.4, an RMS of sqrt(0.26 / 5), whatever the unscored pixels do; a still sequence
    /// flickers by 0.
    #[test]
    fn flicker_is_the_rms_change_between_consecutive_frames() {
        let steps = [0.5f32, 0.6, 0.6, 0.9, 0.9, 0.5];
        let scored: Vec<bool> = (0..64).map(|i| i % 3 != 0).collect();
        let frames: Vec<AoImage> = (0..steps.len())
            .map(|t| {
                image(8, 8, |x, y| match (y * 8 + x) % 3 {
                    0 => (t * 7 % 5) as f32 / 5.0,
                    _ => steps[t],
                })
            })
            .collect();
        let measured = flicker(&frames, &scored).unwrap();
        let expected = (0.26f64 / 5.0).sqrt();
        assert!(
            (measured - expected).abs() < 1e-6,
            "{measured} vs {expected}"
        );
        let still = vec![frames[0].clone(); 4];
        assert_eq!(flicker(&still, &scored).unwrap(), 0.0);
        assert_eq!(flicker(&frames[..1], &scored).unwrap(), 0.0);
        assert!(flicker(&frames, &scored[1..]).is_err());
    }

    /// A checkerboard error of +-d: inside, a pixel's 3x3 mean keeps d/9 of the opposite sign
    /// (5 of one sign, 4 of the other), leaving 8d/9; on an edge or a corner the neighbourhood
    /// balances exactly, leaving d. The grain is the RMS of those, over every pixel.
    #[test]
    fn grain_of_a_checkerboard_is_its_high_pass_residual() {
        let (w, h, d) = (12u32, 9u32, 0.04f64);
        let reference = image(w, h, |x, y| 0.3 + 0.01 * x as f32 + 0.02 * y as f32);
        let converged = image(w, h, |x, y| {
            let sign = if (x + y) % 2 == 0 { 1.0 } else { -1.0 };
            reference.data[(y * w + x) as usize] + sign * d as f32
        });
        let scored = vec![true; (w * h) as usize];
        let interior = f64::from((w - 2) * (h - 2));
        let border = f64::from(w * h) - interior;
        let expected =
            ((interior * (8.0 * d / 9.0).powi(2) + border * d * d) / f64::from(w * h)).sqrt();
        let measured = grain(&converged, &reference, &scored).unwrap();
        assert!(
            (measured - expected).abs() < 1e-6,
            "{measured} vs {expected}"
        );
    }

    /// Only what varies from pixel to pixel counts: a constant bias has no grain, an unscored
    /// pixel with a huge error changes nothing (it is left out of its neighbours' means too),
    /// and white noise of deviation s has grain s sqrt(8/9) inside the image (within 2 % on
    /// 40,000 pixels, whose sampling error is 0.5 %).
    #[test]
    fn grain_ignores_bias_and_unscored_pixels_and_keeps_noise() {
        let (w, h) = (200u32, 200u32);
        let reference = image(w, h, |x, y| ((x * 13 + y * 7) % 17) as f32 / 17.0);
        let biased = image(w, h, |x, y| reference.data[(y * w + x) as usize] - 0.2);
        let all = vec![true; (w * h) as usize];
        assert!(grain(&biased, &reference, &all).unwrap() < 1e-6);

        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        // Uniform on [-s sqrt 3, s sqrt 3]: deviation s.
        let s = 0.03f64;
        let noise: Vec<f32> = (0..w * h)
            .map(|_| ((2.0 * uniform() - 1.0) * s * 3f64.sqrt()) as f32)
            .collect();
        let noisy = image(w, h, |x, y| {
            let i = (y * w + x) as usize;
            reference.data[i] + noise[i]
        });
        // The 2 % of pixels on the border keep a sixth or a quarter of their noise, not a
        // ninth: 0.1 % on the whole.
        let measured = grain(&noisy, &reference, &all).unwrap();
        let expected = s * (8.0f64 / 9.0).sqrt();
        assert!(
            (measured / expected - 1.0).abs() < 0.02,
            "{measured} vs {expected}"
        );
        let mut spoiled = noisy.clone();
        spoiled.data[(100 * w + 100) as usize] = 100.0;
        let mut masked = all.clone();
        masked[(100 * w + 100) as usize] = false;
        let without = grain(&noisy, &reference, &masked).unwrap();
        let with_spoiled = grain(&spoiled, &reference, &masked).unwrap();
        assert_eq!(without, with_spoiled);
    }
}
