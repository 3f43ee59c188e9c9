//! Rollout physics: aircraft data, tire forces and derivatives, the linear
//! small-perturbation model, and the configuration loaders they share.
//!
//! Units: feet, slugs, pounds, seconds; radians inside, degrees only in files and reports.
#![deny(missing_docs)]

pub mod aero;
pub mod aircraft;
pub mod config;
pub mod dynamics;
pub mod linear;
pub mod linearize;
pub mod record;
pub mod run;
pub mod scenario;
pub mod tire;
pub mod units;
pub mod wind;
