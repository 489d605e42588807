//! From noise to the f/2 standing wave at the Floquet wavelength.
use shaken::shallow::{Cycle, Numerics, ShallowParams, linear, scheme::Field, sim};

#[test]
fn noise_grows_into_a_subharmonic_wave_at_the_most_unstable_wavelength() {
    let cycle = Cycle::new(&ShallowParams::default()).unwrap();
    let (k, mu) = linear::most_unstable(&cycle, 20.0);
    assert!(mu.is_subharmonic());
    let lx = 80.0;
    let mut f = Field::flat(640, 1, lx, 1.0);
    sim::add_noise(&mut f, 1e-9, 11);
    let mut layer = sim::Layer::new(cycle.clone(), f, Numerics::default());
    for _ in 0..6 {
        layer.advance_period();
    }
    let before = layer.field.clone();
    layer.advance_period();
    // Every shell of the noise grows at its own Floquet rate, so the peak of the
    // measured growth spectrum is the most unstable wavenumber.
    let (k_sim, ratio) = sim::growth_peak(&before, &layer.field);
    let corr = sim::correlation(&before, &layer.field);
    println!(
        "Floquet: k = {k:.4} (λ = {:.3}), |μ| = {:.4}; simulation: k = {k_sim:.4}, amplitude ratio {ratio:.4}; cycle-to-cycle correlation {corr:.4}",
        std::f64::consts::TAU / k,
        mu.modulus()
    );
    assert!(((k_sim - k) / k).abs() < 0.03, "k {k_sim} vs {k}");
    assert!(((ratio - mu.modulus()) / mu.modulus()).abs() < 0.02);
    // The grown pattern inverts every cycle: an f/2 standing wave.
    assert!(corr < -0.95, "not an f/2 wave: correlation {corr}");
    // Run on into saturation (peaks near 3 h₀, troughs near 0.3 h₀): the pattern
    // repeats every second cycle, inverts in between, and keeps the wavelength.
    for _ in 0..30 {
        layer.advance_period();
    }
    let first = layer.field.clone();
    layer.advance_period();
    let second = layer.field.clone();
    layer.advance_period();
    let (c1, c2) = (
        sim::correlation(&first, &second),
        sim::correlation(&first, &layer.field),
    );
    let lam = sim::dominant_wavelength(&layer.field);
    let hmax = layer.field.h.iter().copied().fold(0.0, f64::max);
    println!(
        "saturated: λ = {lam:.3}, h in [{:.3}, {hmax:.3}], correlation one cycle apart {c1:.4}, two cycles apart {c2:.4}",
        layer.field.min_h()
    );
    assert!(
        layer.field.min_h() < 0.5 && hmax < 10.0,
        "not a saturated pattern"
    );
    assert!(c1 < -0.4, "saturated pattern does not invert: {c1}");
    assert!(c2 > 0.9, "saturated pattern not period 2: {c2}");
    assert!(
        (lam * k / std::f64::consts::TAU - 1.0).abs() < 0.15,
        "saturated λ {lam}"
    );
}
