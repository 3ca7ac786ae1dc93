//! Signal processing: anti-aliased decimation of simulated signals, and the
//! envelope analysis that turns a vibration signal into fault frequencies.
//!
//! Envelope analysis: [`envelope`] (the batched analyzer, start there),
//! [`config`] (what it is given, and the errors it returns),
//! [`report`] (what it returns), [`search`] (where it looks for each fault),
//! [`select`] (the band chosen for the fault lines it shows),
//! [`condition`] (what is taken out of the spectrum first: shaft-synchronous
//! lines, [`tones`], whitening), [`kurtogram`] (the most impulsive band), [`whiten`] (cepstral pre-whitening),
//! [`findings`] (fault-frequency location and diagnosis, into the report):
//! [`line`] (one line's floor, sub-bin frequency and significance),
//! [`rangemax`] (the strongest bin of a window, and of sliding windows), [`quantile`] (medians
//! and quantiles of many bins),
//! [`tracker`] (its mean frequency by phase tracking), [`locate`] (each
//! fault's family of lines), [`diagnosis`] (which families are present),
//! [`notch`] (the SES without an accepted family, for a second one),
//! [`order`] (the SES at uniform phase of a fault's wandering rate);
//! [`input`] (CSV, .npy, WAV), [`synth`] (test signals with known truth),
//! [`plot`] (SES plots).

pub(crate) mod condition;
pub mod config;
pub mod decimate;
pub mod diagnosis;
pub mod envelope;
pub mod findings;
pub(crate) mod floor_median;
pub mod input;
pub mod kurtogram;
pub mod line;
pub mod locate;
pub(crate) mod mirror;
pub mod notch;
pub mod order;
pub mod quantile;
pub mod plot;
pub mod rangemax;
pub mod report;
pub mod resample;
pub(crate) mod rounding;
pub mod search;
pub(crate) mod subtract;
pub mod select;
pub mod synchronous;
pub mod synth;
pub(crate) mod tones;
pub mod tracker;
pub mod whiten;
