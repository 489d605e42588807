//! A bifurcation diagram of the completely inelastic ball through the library:
//! sweep Γ, locate the transitions, print them and draw the figure.
//!
//! `cargo run --release --example ball_bifurcation` (add `-- --quick` for a
//! coarse sweep: 100 Γ values instead of 600; the transitions are located to
//! the same precision).

use shaken::ball::Tolerances;
use shaken::ball::figures::{bifurcation_density, bifurcation_figure, count_samples};
use shaken::ball::locate::locate;
use shaken::ball::sweep::{SweepOptions, bifurcation};
use shaken::ball::transitions::TransitionOptions;
use shaken::output::Progress;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let steps = if std::env::args().any(|a| a == "--quick") {
        100
    } else {
        600
    };
    // Γ from 2 to 5: the rest orbit, the whole-period flight, the period doubling,
    // and the soft landing near 4.6.
    let sweep = SweepOptions {
        gamma_min: 2.0,
        gamma_max: 5.0,
        steps,
        ..SweepOptions::default()
    };
    let tol = Tolerances::default();
    let progress = Progress::new(sweep.steps as u64, "sweep", false);
    let samples = bifurcation(&sweep, tol, &progress)?;
    progress.finish();

    let opts = TransitionOptions {
        gamma_min: 2.0,
        gamma_max: 5.0,
        grid: steps,
        ..TransitionOptions::default()
    };
    let transitions = locate(&opts, tol, &Progress::new(0, "", true))?;
    for t in &transitions {
        println!(
            "{:<20} Γ = {:.10}   {} -> {}",
            t.kind, t.gamma, t.below, t.above
        );
    }

    let path = std::env::temp_dir().join("ball_bifurcation.png");
    let mut density = bifurcation_density(&sweep);
    count_samples(&mut density, &samples);
    bifurcation_figure(density, &transitions, &sweep).save(&path)?;
    println!(
        "{} flights sampled; figure written to {}",
        samples.len(),
        path.display()
    );
    Ok(())
}
