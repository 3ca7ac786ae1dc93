//! Signal processing: anti-aliased decimation of simulated signals, and the
//! envelope analysis that turns a vibration signal into fault frequencies.

pub mod decimate;
