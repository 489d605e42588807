//! `shaken cost edmd`: the statistical error of the height-field structure
//! factor falls as more cycles are averaged.

use shaken::cost::edmd::{TRANSIENT, run};

#[test]
fn structure_factor_error_falls_with_the_cycles_averaged() {
    // A 5σ box, 12 and 48 cycles: 7 and 43 height fields after the transient.
    // For independent samples the band-averaged relative error falls as 1/√n,
    // by sqrt(43/7) = 2.48. Tolerance: the measured ratio lies within a factor
    // 1.5 of that (the 7-sample estimate of each shell's sd scatters by about
    // 27%), and both errors are finite.
    let short = run(5.0, 12, 1e-12).expect("short run");
    let long = run(5.0, 48, 1e-12).expect("long run");
    let expect = ((48 - TRANSIENT) as f64 / (12 - TRANSIENT) as f64).sqrt();
    let ratio = short.spectrum / long.spectrum;
    println!(
        "S(k) relative error: {:.4} (12 cycles), {:.4} (48 cycles), ratio {ratio:.3} vs {expect:.3}",
        short.spectrum, long.spectrum
    );
    assert!(short.spectrum.is_finite() && long.spectrum.is_finite());
    assert!(
        ratio > expect / 1.5 && ratio < expect * 1.5,
        "ratio {ratio} vs {expect}"
    );
}
