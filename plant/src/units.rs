//! Physical constants and the rollout assumptions shared by every model (ft, slug, lbf, s).

/// Sea-level air density, slug/ft^3.
pub const RHO_SL_SLUG_PER_FT3: f64 = 0.0023769;

/// Standard gravity, ft/s^2.
pub const G_FPS2: f64 = 32.174;

/// Dynamic pressure `rho U^2 / 2` at sea level, lbf/ft^2.
pub fn dynamic_pressure_psf(speed_fps: f64) -> f64 {
    0.5 * RHO_SL_SLUG_PER_FT3 * speed_fps * speed_fps
}
