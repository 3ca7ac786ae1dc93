//! The dynamic bearing model: contacts, traction, cage, defects, surfaces
//! and the rings, written once, generic over the scalar (f64 for the
//! reference, f32 for the kernels' CPU twin).

pub mod cage;
pub mod contact;
pub mod bounds;
pub mod cost;
pub mod counted;
pub mod defect;
pub mod dynamics;
pub mod energy;
pub mod hertz_fit;
pub mod params;
pub mod probe;
pub mod real;
pub mod ring;
pub mod state;
pub mod surface;
pub mod traction;

pub use dynamics::Model;
pub use probe::Probe;
pub use params::Params;
pub use real::Real;
pub use state::Layout;
