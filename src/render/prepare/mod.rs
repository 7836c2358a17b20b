//! Preparation of each view's AO in the render world, one job per file: the pipelines, the
//! textures and constants, the bind groups.

mod bind_groups;
mod pipelines;
mod textures;

pub(crate) use bind_groups::{ViewAoBindGroups, prepare_ao_bind_groups};
pub(crate) use pipelines::{
    AoPipelineKey, AoPipelines, CopyBinding, ViewAoPipelines, prepare_ao_pipelines,
};
#[cfg(feature = "inspect")]
pub(crate) use textures::texel_copy_at;
pub(crate) use textures::{ViewAoConstants, ViewAoTextures, prepare_ao_textures};
