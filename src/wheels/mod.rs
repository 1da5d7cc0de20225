//! Wheeled locomotion of a base on steered standard wheels (paper Sec. 3.2, Eq. 6-12).
//!
//! The wheel contact points come from the legs' forward kinematics ([`base`]); the rolling and
//! no-sliding constraints, their ranks and the degree of maneuverability from the steering
//! angles ([`constraints`]); body twist <-> wheel commands as a swerve drive does it
//! ([`swerve`]); pose integration over time ([`odometry`]); and the tables of all these,
//! streamed ([`table`]).
//!
//! Planar conventions: the base frame is parallel to the trunk frame (x right, y forward),
//! centred on the mean of the contact points; a wheel's *heading* is the direction it rolls
//! in, counter-clockwise from the base x axis; a twist is `(vx, vy, omega)` of the base
//! frame, expressed in the base frame, omega counter-clockwise about z.

pub mod base;
pub mod config;
pub mod constraints;
pub mod odometry;
pub mod report;
pub mod swerve;
pub mod table;

pub use base::{Base, Steering, Wheel};
pub use constraints::{Analysis, Icr};
pub use odometry::Pose;
pub use swerve::{Command, Twist};
