//! Rollout physics, free of transport, command line and logging: aircraft data, tire forces
//! and derivatives, aerodynamics, the 6-DOF dynamics, the linear small-perturbation model and
//! its numerical counterpart, wind, and the strict configuration loader the aircraft file uses.
//!
//! Units: feet, slugs, pounds, seconds; radians inside, degrees only in files and reports.
#![deny(missing_docs)]

pub mod aero;
pub mod aircraft;
pub mod autobrake;
pub mod batch;
pub mod brush;
pub mod config;
pub mod contact;
pub mod controls;
pub mod dynamics;
pub mod engine;
pub mod failures;
pub mod fastmath;
pub mod jsbsim;
pub mod linear;
pub mod linearize;
pub mod spoilers;
pub mod state;
pub mod surface;
pub mod tire;
pub mod touchdown;
pub mod units;
pub mod wheel;
pub mod wind;
