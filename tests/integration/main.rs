//! The integration tests, one binary: each module was a test target of its
//! own, and each linked wgpu. `common` holds the helpers they share.

mod common;

mod accuracy;
mod derivatives;
mod diagnostics;
mod embed;
mod export;
mod faces;
mod first_look;
mod folds;
mod hard_solids;
mod measure;
mod page;
mod paper_experiment;
mod proxies;
mod render;
mod robustness;
mod scenes;
mod section;
mod shaders;
mod shadertoy;
mod viewer;
