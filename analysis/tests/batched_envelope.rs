//! `rollout envelope`'s rows and limits on the batched plant against the scalar plant: the
//! README's grid (81 cases, its bisection) and a Monte Carlo grid of random seeds give the
//! same rows and limits, every value to the bit, and so the same envelope.csv.

use std::path::PathBuf;

use analysis::envelope::{Grid, PlantMode, limits};
use analysis::parallel::Threads;

fn scenario() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/scenarios/sgs_1_34_bank_into_swerve.toml")
}

fn both(grid: &Grid) {
    let cases: Vec<usize> = (0..grid.cases).collect();
    let par = Threads(None);
    let scalar = grid
        .run_cases(&cases, PlantMode::Scalar, &par, &|| {})
        .unwrap();
    let batched = grid
        .run_cases(&cases, PlantMode::Batched, &par, &|| {})
        .unwrap();
    assert_eq!(format!("{scalar:?}"), format!("{batched:?}"));
    let ls = limits(grid, &scalar, PlantMode::Scalar, &par).unwrap();
    let lb = limits(grid, &batched, PlantMode::Batched, &par).unwrap();
    assert_eq!(format!("{ls:?}"), format!("{lb:?}"));
}

#[test]
fn the_readme_grid_and_its_bisection_are_the_scalar_plant_s_to_the_bit() {
    let grid = Grid::new(
        &scenario(),
        &[
            "aircraft.gear[0].xn_ft=-0.5:1.5:0.25".into(),
            "wind.crosswind_fps=5:25:2.5".into(),
        ],
        &[],
        None,
        1,
        Some(0.25),
    )
    .unwrap();
    assert_eq!(grid.cases, 81);
    both(&grid);
}

#[test]
fn a_monte_carlo_grid_of_random_seeds_is_the_scalar_plant_s_to_the_bit() {
    let seed = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(7, |d| d.as_nanos() as u64 % 1_000_000);
    eprintln!("Monte Carlo base seed {seed}");
    let grid = Grid::new(
        &scenario(),
        &["wind.crosswind_fps=10:20:5".into()],
        &[
            "wind.turbulence_model=dryden".into(),
            "wind.dryden_w20_fps=25.3".into(),
            "wind.dryden_height_ft=4".into(),
        ],
        Some(12),
        seed,
        None,
    )
    .unwrap();
    both(&grid);
}
