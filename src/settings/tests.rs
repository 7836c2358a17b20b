//! Unit and property tests of the settings: defaults, presets and sanitizing.

mod unit {
    use crate::settings::*;

    #[test]
    fn defaults_are_the_seed_values() {
        let s = SsaoSettings::default();
        assert_eq!(
            (s.kernel_size, s.radius, s.depth_bias, s.intensity),
            (64, 0.5, 0.025, 1.0)
        );
        let p = SsaoPlusSettings::default();
        assert_eq!(
            (p.kernel_size, p.radius, p.depth_bias, p.intensity),
            (64, 0.5, 0.025, 1.0)
        );
        let h = HbaoSettings::seed();
        assert_eq!((h.radius, h.sine_bias, h.intensity), (2.0, 0.1, 1.5));
        assert_eq!((h.directions, h.steps), (8, 4));
        assert_eq!(h.estimator, HbaoEstimator::GlSsao);
        assert_eq!(HbaoSettings::default().estimator, HbaoEstimator::Cosine);
        assert_eq!(
            AoBlur::bilateral(),
            AoBlur::Bilateral {
                radius: 4,
                sharpness: 40.0
            }
        );
        for algorithm in [
            AoAlgorithm::Ssao(s),
            AoAlgorithm::SsaoPlus(p),
            AoAlgorithm::Hbao(h),
            AoAlgorithm::Hbao(HbaoSettings::default().with_counts(8, 12)),
        ] {
            assert!(
                algorithm.sanitized().1.is_empty(),
                "{algorithm:?} defaults must be valid"
            );
            assert_eq!(
                algorithm.with_preset(AoPreset::High),
                algorithm,
                "High is the seed"
            );
        }
    }

    /// The default a game gets is the balanced quality, exactly the report's
    /// `hbao-cosine-half/2x8/bilateral` settings (its `default` row), not the seed's SSAO.
    #[test]
    fn the_default_is_the_balanced_quality() {
        let default = AmbientOcclusion::default();
        assert_eq!(default, AoQuality::Balanced.settings());
        let AoAlgorithm::Hbao(h) = default.algorithm else {
            panic!("default algorithm {:?}", default.algorithm)
        };
        assert_eq!(
            (h.estimator, h.directions, h.steps, h.radius),
            (HbaoEstimator::Cosine, 2, 8, 0.5)
        );
        assert_eq!(
            (default.resolution, default.blur, default.temporal),
            (
                AoResolution::Half,
                AoBlur::bilateral(),
                AoTemporal::with_taa()
            )
        );
        assert_eq!(default.thickness, AoThickness::Infinite);
        assert!(!default.depth_pyramid);
        // Every level is valid as it stands (no clamp warning for a game that names one).
        for quality in AoQuality::ALL {
            let settings = AmbientOcclusion::from(quality);
            assert!(settings.sanitized().1.is_empty(), "{quality:?}");
        }
        // Cheapest first: the single-frame levels' samples per AO texel grow (Ultra spends
        // High's on a second depth layer), then Temporal's 16 a frame, which add up over its
        // history; all at half resolution, only Ultra with back faces.
        let samples = AoQuality::ALL.map(|q| match q.settings().algorithm {
            AoAlgorithm::Hbao(h) => h.directions * h.steps,
            other => panic!("{q:?} runs {other:?}"),
        });
        assert_eq!(samples, [8, 16, 32, 32, 16]);
        // Only Temporal keeps a history (and so reads motion vectors).
        assert!(
            AoQuality::ALL
                .iter()
                .all(|&q| q.settings().reads_motion_vectors() == (q == AoQuality::Temporal))
        );
        for quality in AoQuality::ALL {
            let settings = quality.settings();
            assert_eq!(settings.resolution, AoResolution::Half, "{quality:?}");
            let back_faces = matches!(settings.thickness, AoThickness::BackFaces { .. });
            assert_eq!(back_faces, quality == AoQuality::Ultra, "{quality:?}");
        }
    }

    /// Bug guarded: `..default()` on the way to a camera's settings changing the cost class
    /// (the HBAO constructor at full resolution and the high preset's 8 x 12 made the README's
    /// radius tweak cost 2.7 times the default).
    #[test]
    fn every_default_on_the_path_agrees_with_the_default_level() {
        let level = AmbientOcclusion::default();
        assert_eq!(AmbientOcclusion::hbao(HbaoSettings::default()), level);
        let from_parts = AmbientOcclusion {
            algorithm: AoAlgorithm::default(),
            blur: AoBlur::default(),
            resolution: AoResolution::default(),
            thickness: AoThickness::default(),
            depth_pyramid: bool::default(),
            temporal: AoTemporal::default(),
        };
        assert_eq!(from_parts, level);
        // The README's tweak is the default at another radius, nothing else.
        let tweaked = AmbientOcclusion::hbao(HbaoSettings {
            radius: 1.0,
            ..default()
        });
        assert_eq!(tweaked, level.with_radius(1.0));
        let AoAlgorithm::Hbao(h) = level.algorithm else {
            panic!("default algorithm {:?}", level.algorithm)
        };
        assert_eq!(NormalSource::default(), h.normals);
        assert_eq!((h.directions, h.steps), (2, AoQuality::BALANCED_STEPS));
        assert_eq!(
            HbaoSettings::default().with_counts(8, 12),
            HbaoSettings {
                directions: 8,
                steps: 12,
                ..default()
            }
        );
    }

    #[test]
    fn presets_grow_in_samples() {
        let counts = |a: AoAlgorithm| match a {
            AoAlgorithm::Ssao(s) => s.kernel_size,
            AoAlgorithm::SsaoPlus(s) => s.kernel_size,
            AoAlgorithm::Hbao(s) => s.directions * s.steps,
        };
        for base in [
            AoAlgorithm::Ssao(default()),
            AoAlgorithm::SsaoPlus(default()),
            AoAlgorithm::Hbao(default()),
        ] {
            let [low, medium, high] = AoPreset::ALL.map(|p| counts(base.with_preset(p)));
            assert!(
                low < medium && medium < high,
                "{base:?}: {low} {medium} {high}"
            );
        }
    }

    #[test]
    fn bad_values_are_clamped_with_one_message_each() {
        let bad = SsaoSettings {
            kernel_size: 0,
            radius: f32::NAN,
            depth_bias: -1.0,
            intensity: f32::INFINITY,
        };
        let (algorithm, messages) = AoAlgorithm::Ssao(bad).sanitized();
        let AoAlgorithm::Ssao(s) = algorithm else {
            unreachable!()
        };
        assert_eq!(s.kernel_size, 1);
        assert_eq!(s.radius, 0.5);
        assert_eq!(s.depth_bias, 0.0);
        assert_eq!(s.intensity, MAX_INTENSITY);
        assert_eq!(messages.len(), 4, "{messages:?}");
    }

    #[test]
    fn hbao_and_blur_extremes_are_clamped() {
        let settings = AmbientOcclusion {
            algorithm: AoAlgorithm::Hbao(HbaoSettings {
                estimator: HbaoEstimator::Horizon,
                directions: 0,
                steps: 1000,
                radius: f32::INFINITY,
                sine_bias: 2.0,
                intensity: -1.0,
                max_screen_radius: 0.0,
                normals: NormalSource::FromDepth,
            }),
            blur: AoBlur::Bilateral {
                radius: 0,
                sharpness: f32::NAN,
            },
            resolution: AoResolution::Half,
            // Read by the cosine estimator only: the horizon estimator's is dropped.
            thickness: AoThickness::Constant(0.1),
            depth_pyramid: true,
            temporal: AoTemporal::Accumulate { max_frames: 0 },
        };
        let (clamped, messages) = settings.sanitized();
        assert_eq!(messages.len(), 10, "{messages:?}");
        assert_eq!(clamped.thickness, AoThickness::Infinite);
        assert_eq!(clamped.temporal, AoTemporal::Accumulate { max_frames: 1 });
        let long = settings.with_temporal(AoTemporal::Accumulate { max_frames: 17 });
        assert_eq!(
            long.sanitized().0.temporal,
            AoTemporal::Accumulate { max_frames: 16 },
            "a history counts 16 frames at most"
        );
        let AoAlgorithm::Hbao(h) = clamped.algorithm else {
            unreachable!()
        };
        assert_eq!((h.directions, h.steps), (1, MAX_STEPS));
        assert_eq!(
            (h.radius, h.sine_bias, h.intensity),
            (MAX_RADIUS, 0.99, 0.0)
        );
        assert_eq!(
            clamped.blur,
            AoBlur::Bilateral {
                radius: 1,
                sharpness: 40.0
            }
        );
        assert!(clamped.sanitized().1.is_empty(), "sanitizing is idempotent");
    }

    #[test]
    fn radius_extremes_are_clamped_and_bias_follows_radius() {
        let (a, _) = AoAlgorithm::SsaoPlus(SsaoPlusSettings {
            radius: 0.0,
            ..default()
        })
        .sanitized();
        let AoAlgorithm::SsaoPlus(s) = a else {
            unreachable!()
        };
        assert_eq!(s.radius, MIN_RADIUS);
        assert!(s.depth_bias <= s.radius);
    }

    #[test]
    fn only_prepass_normal_sources_need_the_normal_prepass() {
        assert!(!AoAlgorithm::Ssao(default()).reads_prepass_normals());
        assert!(AoAlgorithm::SsaoPlus(default()).reads_prepass_normals());
        assert!(!AoAlgorithm::Hbao(default()).reads_prepass_normals());
        let from_depth = SsaoPlusSettings {
            normals: NormalSource::FromDepth,
            ..default()
        };
        assert!(!AoAlgorithm::SsaoPlus(from_depth).reads_prepass_normals());
    }

    /// `with_radius` and `with_intensity` set what `radius()` and `intensity()` read, on every
    /// algorithm, and nothing else; `quality()` names a level only while the settings are it.
    /// Bugs guarded: a builder that writes the wrong field or algorithm, a level read back from
    /// settings that differ from it.
    #[test]
    fn builders_set_radius_and_intensity_and_levels_read_back() {
        for settings in [
            AmbientOcclusion::ssao(SsaoSettings::default()),
            AmbientOcclusion::ssao_plus(SsaoPlusSettings::default()),
            AmbientOcclusion::default(),
        ] {
            let tuned = settings.with_radius(1.25).with_intensity(2.5);
            assert_eq!(tuned.algorithm.radius(), 1.25);
            assert_eq!(tuned.algorithm.intensity(), 2.5);
            let restored = tuned
                .with_radius(settings.algorithm.radius())
                .with_intensity(settings.algorithm.intensity());
            assert_eq!(restored, settings);
        }
        for quality in AoQuality::ALL {
            assert_eq!(quality.settings().quality(), Some(quality));
            assert_eq!(quality.settings().with_radius(0.75).quality(), None);
        }
        assert_eq!(
            AmbientOcclusion::default().quality(),
            Some(AoQuality::Balanced)
        );
    }
}

mod properties {
    use crate::kernel::SplitMix64;
    use crate::settings::*;

    /// Any f32 bit pattern: NaNs, infinities, subnormals, negatives and huge values included.
    fn any_f32(rng: &mut SplitMix64) -> f32 {
        match rng.next_u64() % 4 {
            0 => f32::from_bits(rng.next_u64() as u32),
            1 => [
                f32::NAN,
                f32::INFINITY,
                f32::NEG_INFINITY,
                0.0,
                -0.0,
                1e-6,
                1e6,
            ][rng.next_u64() as usize % 7],
            _ => (rng.next_f32() - 0.25) * 4.0,
        }
    }

    fn any_count(rng: &mut SplitMix64) -> u32 {
        match rng.next_u64() % 3 {
            0 => rng.next_u64() as u32,
            _ => (rng.next_u64() % 300) as u32,
        }
    }

    fn any_settings(rng: &mut SplitMix64) -> AmbientOcclusion {
        let normals = [NormalSource::Prepass, NormalSource::FromDepth][rng.next_u64() as usize % 2];
        let algorithm = match rng.next_u64() % 3 {
            0 => AoAlgorithm::Ssao(SsaoSettings {
                kernel_size: any_count(rng),
                radius: any_f32(rng),
                depth_bias: any_f32(rng),
                intensity: any_f32(rng),
            }),
            1 => AoAlgorithm::SsaoPlus(SsaoPlusSettings {
                kernel_size: any_count(rng),
                radius: any_f32(rng),
                depth_bias: any_f32(rng),
                intensity: any_f32(rng),
                normals,
            }),
            _ => AoAlgorithm::Hbao(HbaoSettings {
                estimator: HbaoEstimator::ALL[rng.next_u64() as usize % 3],
                directions: any_count(rng),
                steps: any_count(rng),
                radius: any_f32(rng),
                sine_bias: any_f32(rng),
                intensity: any_f32(rng),
                max_screen_radius: any_f32(rng),
                normals,
            }),
        };
        let blur = match rng.next_u64() % 3 {
            0 => AoBlur::None,
            1 => AoBlur::Box4x4,
            _ => AoBlur::Bilateral {
                radius: any_count(rng),
                sharpness: any_f32(rng),
            },
        };
        let resolution = [AoResolution::Full, AoResolution::Half][rng.next_u64() as usize % 2];
        let thickness = match rng.next_u64() % 3 {
            0 => AoThickness::Infinite,
            1 => AoThickness::Constant(any_f32(rng)),
            _ => AoThickness::BackFaces {
                fallback: any_f32(rng),
            },
        };
        let temporal = match rng.next_u64() % 3 {
            0 => AoTemporal::Off,
            1 => AoTemporal::WithTaa {
                max_frames: any_count(rng),
            },
            _ => AoTemporal::Accumulate {
                max_frames: any_count(rng),
            },
        };
        AmbientOcclusion {
            algorithm,
            blur,
            resolution,
            thickness,
            depth_pyramid: rng.next_u64().is_multiple_of(2),
            temporal,
        }
    }

    /// For 20,000 random settings: every sanitized parameter is finite and in its documented
    /// range, sanitizing twice changes nothing and reports nothing, and valid input passes
    /// through untouched without a message.
    #[test]
    fn sanitized_settings_are_always_in_range_and_idempotent() {
        let mut rng = SplitMix64::new(2024);
        for _ in 0..20_000 {
            let input = any_settings(&mut rng);
            let (clean, messages) = input.sanitized();
            let in_range = |v: f32, lo: f32, hi: f32| v.is_finite() && (lo..=hi).contains(&v);
            match clean.algorithm {
                AoAlgorithm::Ssao(s) => {
                    assert!((1..=MAX_KERNEL_SIZE).contains(&s.kernel_size));
                    assert!(in_range(s.radius, MIN_RADIUS, MAX_RADIUS));
                    assert!(in_range(s.depth_bias, 0.0, s.radius));
                    assert!(in_range(s.intensity, 0.0, MAX_INTENSITY));
                }
                AoAlgorithm::SsaoPlus(s) => {
                    assert!((1..=MAX_KERNEL_SIZE).contains(&s.kernel_size));
                    assert!(in_range(s.radius, MIN_RADIUS, MAX_RADIUS));
                    assert!(in_range(s.depth_bias, 0.0, s.radius));
                    assert!(in_range(s.intensity, 0.0, MAX_INTENSITY));
                }
                AoAlgorithm::Hbao(s) => {
                    assert!((1..=MAX_DIRECTIONS).contains(&s.directions));
                    assert!((1..=MAX_STEPS).contains(&s.steps));
                    assert!(in_range(s.radius, MIN_RADIUS, MAX_RADIUS));
                    assert!(in_range(s.sine_bias, 0.0, 0.99));
                    assert!(in_range(s.intensity, 0.0, MAX_INTENSITY));
                    assert!(in_range(s.max_screen_radius, 0.001, 1.0));
                }
            }
            match clean.thickness {
                AoThickness::Infinite => {}
                thickness => {
                    assert!(clean.reads_thickness(), "{input:?} -> {clean:?}");
                    assert!(in_range(thickness.metres(), 1.0e-4, 1.0e4));
                }
            }
            if let Some(max_frames) = clean.temporal.max_frames() {
                assert!(crate::ranges::HISTORY_FRAMES.contains(&max_frames));
            }
            if let AoBlur::Bilateral { radius, sharpness } = clean.blur {
                assert!((1..=MAX_BLUR_RADIUS).contains(&radius));
                assert!(in_range(sharpness, 0.0, 1.0e4));
            }
            let (again, again_messages) = clean.sanitized();
            assert_eq!(again, clean);
            assert!(again_messages.is_empty(), "{again_messages:?}");
            // Bit-identical input and output (NaN != NaN, so compare debug strings) means no
            // message; any change means at least one.
            let unchanged = format!("{input:?}") == format!("{clean:?}");
            assert_eq!(
                messages.is_empty(),
                unchanged,
                "{input:?} -> {clean:?}: {messages:?}"
            );
        }
    }

    /// Presets keep every other parameter and produce valid settings. A preset that also reset
    /// the radius, bias, intensity or estimator (say, by building from `default()`) fails:
    /// putting the original sample counts back must give the original settings.
    #[test]
    fn presets_change_only_sample_counts() {
        let mut rng = SplitMix64::new(7);
        for _ in 0..1000 {
            let (clean, _) = any_settings(&mut rng).sanitized();
            for preset in AoPreset::ALL {
                let with = clean.algorithm.with_preset(preset);
                assert!(with.sanitized().1.is_empty());
                let restored = match (with, clean.algorithm) {
                    (AoAlgorithm::Ssao(a), AoAlgorithm::Ssao(b)) => {
                        AoAlgorithm::Ssao(SsaoSettings {
                            kernel_size: b.kernel_size,
                            ..a
                        })
                    }
                    (AoAlgorithm::SsaoPlus(a), AoAlgorithm::SsaoPlus(b)) => {
                        AoAlgorithm::SsaoPlus(SsaoPlusSettings {
                            kernel_size: b.kernel_size,
                            ..a
                        })
                    }
                    (AoAlgorithm::Hbao(a), AoAlgorithm::Hbao(b)) => {
                        AoAlgorithm::Hbao(HbaoSettings {
                            directions: b.directions,
                            steps: b.steps,
                            ..a
                        })
                    }
                    (a, b) => panic!("a preset changed the algorithm: {b:?} -> {a:?}"),
                };
                assert_eq!(restored, clean.algorithm, "{preset:?}");
            }
        }
    }
}
