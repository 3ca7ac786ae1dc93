//! ballpass: dynamic simulation of the ball passing frequencies of rolling
//! ball bearings with localized defects (Niu et al., J. Sound Vib. 2015),
//! with a CPU f64 reference and a GPU f32 ensemble of the same model.
//!
//! The folders follow the design:
//! - [`bearing`]: geometry, kinematic frequencies, Hertz contact;
//! - [`config`]: the case TOML schema, presets, validation;
//! - [`model`]: equations of motion (contacts, traction, cage, defects);
//! - [`quasistatic`]: the Jones–Harris equilibrium that starts a run;
//! - [`integrate`]: fixed-step RK4 and adaptive RKF45;
//! - [`sim`]: running one case on the f64 reference and deriving BPFs from it;
//! - [`design`]: variants of a base case (sweep axes, random draws, the
//!   integer rule), shared by ensembles and studies;
//! - [`kernel`]: the contract of the f32 engines (buffer layout shared with
//!   the shaders, variant state, schedule, the `Engine` trait);
//! - [`gpu`]: the WGSL engine (device, shader composition, host side);
//! - [`cpu`]: the shaders' f32 twins on the CPU, and their engine;
//! - [`ensemble`]: many variants driven through an engine in lockstep;
//! - [`signal`]: envelope analysis of vibration signals;
//! - [`store`]: the chunk files of studies and data sets (resume, shards,
//!   the run's hash, merge);
//! - [`study`], [`dataset`]: parameter studies and labelled data sets;
//! - [`io`]: .npy, tables, plots and other files;
//! - [`cli`]: the `ballpass` command;
//! - [`interrupt`]: stopping a run from outside (Ctrl-C in Python);
//! - `python` (feature `python`): the `ballpass` Python package's native module.
//!
//! Each module uses only those listed before it (`io`, `signal` and
//! `interrupt` aside, which use none of the others), so the crate's modules form no loop.

// Comparisons are written `!(x > 0.0)` on purpose: they reject NaN.
// Index loops over state components mirror the WGSL kernels line by line.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop, clippy::too_many_arguments, clippy::type_complexity)]

pub mod bearing;
pub mod cli;
pub mod config;
pub mod cpu;
pub mod dataset;
pub mod design;
pub mod ensemble;
pub mod gpu;
pub mod integrate;
pub mod interrupt;
pub mod io;
pub mod kernel;
pub mod model;
pub mod quasistatic;
pub mod signal;
pub mod sim;
pub mod store;
pub mod study;

#[cfg(feature = "python")]
mod python;
