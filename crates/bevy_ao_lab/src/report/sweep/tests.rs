//! Tests of `sweep.rs`.

use super::*;

/// A floor row of `size` whose one pass has these statistics.
fn row(size: u32, median_ms: f64, p95_ms: f64, frame_ms: f64, ao: Option<f32>) -> SweepRow {
    let stats = TimingStats {
        median_ms,
        p95_ms,
        count: 5,
    };
    SweepRow {
        config: SweepConfig::Floor,
        width: size,
        height: size,
        passes: vec![(AoPass::Floor, Some(stats))],
        frame_ms,
        ao: ao.map(|v| vec![v]),
        bytes_per_pixel: Some(1.0),
        ao_format: None,
        budget: None,
    }
}

#[test]
fn rounds_merge_into_the_median_of_their_medians() {
    let (a, b) = (UVec2::splat(8), UVec2::splat(16));
    // Step a once, step b in three rounds, the middle one slow (a busy machine).
    let steps = [(0, a), (1, b), (0, b), (1, b), (0, b), (1, b)];
    let rows = vec![
        row(8, 1.0, 1.5, 10.0, Some(0.5)),
        row(16, 10.0, 11.0, 20.0, None),
        row(16, 2.0, 2.5, 20.0, None),
        row(16, 30.0, 40.0, 90.0, Some(0.25)),
        row(16, 4.0, 4.5, 20.0, None),
        row(16, 12.0, 13.0, 25.0, None),
    ];
    let merged = merge_rounds(&steps, rows);
    // One row per distinct step, in the order each first ran.
    assert_eq!(merged.len(), 3);
    let stats = |r: &SweepRow| r.passes[0].1.unwrap();
    assert_eq!(stats(&merged[0]).median_ms, 1.0, "a single round is kept");
    // Config 1 at b: rounds 10, 30, 12 -> 12 (not the mean, 17.3); p95 the largest, 40;
    // samples 3 x 5; frame time the median, 25; the AO image of the round that had one.
    let slow = &merged[1];
    assert_eq!(stats(slow).median_ms, 12.0);
    assert_eq!(stats(slow).p95_ms, 40.0);
    assert_eq!(stats(slow).count, 15);
    assert_eq!(slow.frame_ms, 25.0);
    assert_eq!(slow.ao, Some(vec![0.25]));
    // Config 0 at b: rounds 2 and 4 (odd steps interleaved with config 1's) -> 3.
    assert_eq!(stats(&merged[2]).median_ms, 3.0);
    assert_eq!(merged[2].ao, None);
}
