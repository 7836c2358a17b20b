//! A view's temporal history ([`AoTemporal`](crate::AoTemporal)): two textures on the AO's
//! grid that swap every frame (last frame's is read, this frame's written), and what decides
//! whether last frame's may be read at all.

use std::sync::atomic::{AtomicU32, Ordering};

use bevy::image::ToExtents;
use bevy::math::{Mat4, UVec2, UVec4};
use bevy::prelude::*;
use bevy::render::render_resource::{
    Texture, TextureDescriptor, TextureDimension, TextureUsages, TextureView,
};
use bevy::render::renderer::RenderDevice;

use super::ExtractedAo;
use super::plan::HISTORY_FORMAT;
use crate::AoTemporal;

/// What a frame of a view was like, to tell a continuation from a cut.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct HistoryFrame {
    /// The camera's transform.
    pub world_from_view: Mat4,
    /// The projection.
    pub clip_from_view: Mat4,
    /// The viewport (x, y, width, height in physical pixels).
    pub viewport: UVec4,
    /// The settings and plan.
    pub settings: ExtractedAo,
}

impl HistoryFrame {
    /// Whether going from `self` to `next` cuts the history: a change of projection, viewport
    /// or settings, or a camera that moved further than [`AoTemporal::CUT_DISTANCE`] or turned
    /// further than [`AoTemporal::CUT_ANGLE`].
    pub(crate) fn is_cut(&self, next: &HistoryFrame) -> bool {
        if self.clip_from_view != next.clip_from_view
            || self.viewport != next.viewport
            || self.settings != next.settings
        {
            return true;
        }
        let (_, rotation, translation) = self.world_from_view.to_scale_rotation_translation();
        let (_, next_rotation, next_translation) =
            next.world_from_view.to_scale_rotation_translation();
        translation.distance(next_translation) > AoTemporal::CUT_DISTANCE
            || rotation.angle_between(next_rotation) > AoTemporal::CUT_ANGLE
    }
}

/// The history textures of one view, and the last frame they were written in.
#[derive(Component)]
pub struct ViewAoHistory {
    /// Two textures (none in unit tests, which run no GPU).
    textures: Vec<(Texture, TextureView)>,
    /// Texels per side: the AO's grid.
    size: UVec2,
    /// Which texture this frame writes; the other holds last frame's history.
    write: usize,
    /// The frame last prepared: its number and what it was like.
    prepared: Option<(u32, HistoryFrame)>,
    /// One more than the number of the last frame whose temporal pass was recorded (0: none).
    /// Set by the pass itself, which alone knows that every pipeline was ready.
    ran: AtomicU32,
}

impl ViewAoHistory {
    /// Two zeroed (so "no history") textures of `size` texels.
    pub(crate) fn new(device: &RenderDevice, size: UVec2) -> Self {
        let texture = |label| {
            let texture = device.create_texture(&TextureDescriptor {
                label: Some(label),
                size: size.to_extents(),
                mip_level_count: 1,
                sample_count: 1,
                dimension: TextureDimension::D2,
                format: HISTORY_FORMAT,
                // COPY_SRC: read back by the test harness.
                usage: TextureUsages::STORAGE_BINDING
                    | TextureUsages::TEXTURE_BINDING
                    | TextureUsages::COPY_SRC,
                view_formats: &[],
            });
            let view = texture.create_view(&default());
            (texture, view)
        };
        Self {
            textures: vec![texture("bevy_ao_history_a"), texture("bevy_ao_history_b")],
            size,
            write: 0,
            prepared: None,
            ran: AtomicU32::new(0),
        }
    }

    /// Texels per side.
    pub(crate) fn size(&self) -> UVec2 {
        self.size
    }

    /// Starts frame `frame_number`, described by `frame`: swaps the textures and returns
    /// `(previous_view_from_view, valid)`, valid when the temporal pass ran in the frame before
    /// and nothing cut the history since. The reprojection is the identity where it is not
    /// valid.
    pub(crate) fn begin_frame(&mut self, frame_number: u32, frame: HistoryFrame) -> (Mat4, bool) {
        self.write ^= 1;
        let ran_last_frame = *self.ran.get_mut() == frame_number;
        let continues = self
            .prepared
            .as_ref()
            .filter(|(number, last)| {
                ran_last_frame && number.wrapping_add(1) == frame_number && !last.is_cut(&frame)
            })
            .map(|(_, last)| last.world_from_view.inverse() * frame.world_from_view);
        self.prepared = Some((frame_number, frame));
        match continues {
            Some(reprojection) => (reprojection, true),
            None => (Mat4::IDENTITY, false),
        }
    }

    /// Records that this frame's temporal pass was recorded, so next frame may read what it
    /// writes (called by the pass).
    pub(crate) fn mark_run(&self) {
        if let Some((number, _)) = &self.prepared {
            self.ran.store(number.wrapping_add(1), Ordering::Relaxed);
        }
    }

    /// Last frame's history (read) and this frame's (written).
    pub(crate) fn read_and_write(&self) -> (&TextureView, &TextureView) {
        (
            &self.textures[self.write ^ 1].1,
            &self.textures[self.write].1,
        )
    }

    /// The texture this frame writes (after the frame: the newest history).
    #[cfg(feature = "inspect")]
    pub(crate) fn written(&self) -> &Texture {
        &self.textures[self.write].0
    }
}

/// One texel of a history as read back (`unpack_history` in temporal.wgsl).
#[cfg(feature = "inspect")]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HistoryTexel {
    /// The accumulated visibility.
    pub ao: f32,
    /// The frames it averages; 0 where the texel holds no history (sky, never written).
    pub frames: u32,
    /// The view depth of the surface it saw.
    pub depth: f32,
}

#[cfg(feature = "inspect")]
impl HistoryTexel {
    /// Decodes a texel: bits 0-15 the depth as binary16, 16-27 the visibility as 12-bit unorm,
    /// 28-31 the frames less one.
    pub fn unpack(bits: u32) -> Self {
        let depth = half::f16::from_bits((bits & 0xffff) as u16).to_f32();
        let frames = match depth > 0.0 {
            true => (bits >> 28) + 1,
            false => 0,
        };
        Self {
            ao: ((bits >> 16) & 0xfff) as f32 / 4095.0,
            frames,
            depth,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{AmbientOcclusion, HbaoSettings};
    use bevy::math::{Quat, Vec3};

    fn frame(translation: Vec3, rotation: Quat, settings: &AmbientOcclusion) -> HistoryFrame {
        let (sanitized, _) = settings.sanitized();
        HistoryFrame {
            world_from_view: Mat4::from_rotation_translation(rotation, translation),
            clip_from_view: Mat4::perspective_infinite_reverse_rh(1.0, 16.0 / 9.0, 0.1),
            viewport: UVec4::new(0, 0, 320, 180),
            settings: ExtractedAo {
                algorithm: sanitized.algorithm,
                blur: sanitized.blur,
                thickness: sanitized.thickness,
                plan: super::super::plan::PassPlan::new(&sanitized, false),
                samples: 1,
                camera_has_normal_prepass: false,
                camera_has_taa: false,
            },
        }
    }

    /// Small moves continue the history; a jump, a turn past the angle, a new projection,
    /// viewport or settings cut it. Each threshold is probed on both sides.
    #[test]
    fn cuts_are_jumps_turns_and_changes() {
        let settings = AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
            .with_resolution(crate::AoResolution::Full)
            .with_temporal(crate::AoTemporal::accumulate());
        let start = frame(Vec3::ZERO, Quat::IDENTITY, &settings);
        let near = AoTemporal::CUT_DISTANCE * 0.9;
        let far = AoTemporal::CUT_DISTANCE * 1.1;
        assert!(!start.is_cut(&start));
        assert!(!start.is_cut(&frame(Vec3::X * near, Quat::IDENTITY, &settings)));
        assert!(start.is_cut(&frame(Vec3::X * far, Quat::IDENTITY, &settings)));
        let turn = |angle: f32| Quat::from_rotation_y(angle);
        let small = turn(AoTemporal::CUT_ANGLE * 0.9);
        assert!(!start.is_cut(&frame(Vec3::ZERO, small, &settings)));
        let large = turn(AoTemporal::CUT_ANGLE * 1.1);
        assert!(start.is_cut(&frame(Vec3::ZERO, large, &settings)));
        let mut projection = start.clone();
        projection.clip_from_view = Mat4::perspective_infinite_reverse_rh(1.1, 16.0 / 9.0, 0.1);
        assert!(start.is_cut(&projection));
        let mut resized = start.clone();
        resized.viewport.z += 1;
        assert!(start.is_cut(&resized));
        let other = settings.with_preset(crate::AoPreset::Low);
        assert!(start.is_cut(&frame(Vec3::ZERO, Quat::IDENTITY, &other)));
    }

    #[cfg(feature = "inspect")]
    #[test]
    fn unpack_reads_the_shaders_layout() {
        // Depth 2.5 (binary16 0x4100), visibility 2048 / 4095, 7 frames.
        let bits = 0x4100 | (2048 << 16) | (6 << 28);
        let texel = HistoryTexel::unpack(bits);
        assert_eq!(texel.depth, 2.5);
        assert_eq!(texel.frames, 7);
        assert!((texel.ao - 2048.0 / 4095.0).abs() < 1e-7);
        assert_eq!(HistoryTexel::unpack(0).frames, 0, "never written");
    }

    /// The history is valid only on the frame right after one whose pass ran, and its
    /// reprojection takes a point of this frame's view space to last frame's: after the camera
    /// moved 1 m to +x, a point 3 m straight ahead was 1 m to the right of last frame's axis.
    #[test]
    fn history_continues_only_from_the_frame_before_and_reprojects() {
        let settings = AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
            .with_resolution(crate::AoResolution::Full)
            .with_temporal(crate::AoTemporal::accumulate());
        let at = |x: f32| frame(Vec3::X * x, Quat::IDENTITY, &settings);
        let mut history = ViewAoHistory {
            textures: Vec::new(),
            size: UVec2::ONE,
            write: 0,
            prepared: None,
            ran: AtomicU32::new(0),
        };
        let (_, valid) = history.begin_frame(10, at(0.0));
        assert!(!valid, "first frame");
        history.mark_run();
        let (reprojection, valid) = history.begin_frame(11, at(1.0));
        assert!(valid);
        let previous = reprojection.transform_point3(Vec3::new(0.0, 0.0, -3.0));
        assert!(
            previous.distance(Vec3::new(1.0, 0.0, -3.0)) < 1e-6,
            "{previous}"
        );
        // Frame 11's pass did not run (say, pipelines compiling): frame 12 starts over, and so
        // does a frame after a gap.
        assert!(!history.begin_frame(12, at(1.0)).1);
        history.mark_run();
        assert!(!history.begin_frame(14, at(1.0)).1, "a skipped frame");
        history.mark_run();
        assert!(history.begin_frame(15, at(1.0)).1, "ran in frame 14");
        // The textures swap every frame.
        let write = history.write;
        history.begin_frame(16, at(1.0));
        assert_ne!(history.write, write);
    }
}
