//! `shaken cost edmd`: the systematic error each knob leaves in the layer's
//! mean flight time, told apart from the statistical error of the runs.

use shaken::cost::edmd::{BASE, Knob, KnobKind, Plan, Setting};
use shaken::output::Progress;

#[test]
fn a_large_effect_is_resolved_and_none_is_not() {
    // A 7σ box, 20 cycles, six seeds; the statistical error of one run's mean
    // flight time is about 0.003 cycles.
    // - t_c = 0.1 √(σ/g) against 1e-4: a grain's collisions within 0.1 √(σ/g)
    //   of its last one are elastic, so a layer resting on the plate, where
    //   collisions come far faster, hardly dissipates. The mean flight time falls
    //   from 0.80 to 0.29 cycles (one seed, 30 cycles): a systematic error a
    //   hundred times the statistical one, so it must be resolved.
    // - plate_tol = 1e-11 against 1e-15: a root error of 1e-11 of the time
    //   scale moves a flight by far less than 1e-6 cycles. The runs still differ
    //   (the layer is chaotic), but only statistically: the point must not be
    //   resolved, and its error must stay within a few standard errors.
    // - 20 cycles against 20: the same flights of the same runs, so exactly 0
    //   with a statistical error of exactly 0 (unpaired, it would be √2 SE);
    //   10 cycles is a prefix of the same runs, charged half their time.
    let base = Setting { cycles: 20, ..BASE };
    let plan = Plan {
        base,
        knobs: vec![
            Knob {
                kind: KnobKind::ContactTime,
                values: vec![0.1],
                reference: 1e-4,
            },
            Knob {
                kind: KnobKind::PlateTol,
                values: vec![1e-11],
                reference: 1e-15,
            },
            Knob {
                kind: KnobKind::Cycles,
                values: vec![10.0, 20.0],
                reference: 20.0,
            },
        ],
        seeds: (1..=6).collect(),
    };
    assert_eq!(plan.runs(), 4 * 6);
    let p = plan.sweep(&Progress::new(0, "", true)).expect("sweep");
    for q in &p {
        println!(
            "{:<40} {:>8.0e} error {:.4} ± {:.4} resolved {} ({:.2} s)",
            q.curve,
            q.setting,
            q.error,
            q.stat.unwrap(),
            q.resolved(),
            q.seconds
        );
    }
    let [tc, tol, ten, twenty] = &p[..] else {
        panic!("{} points", p.len())
    };
    let se = |q: &shaken::cost::Point| q.stat.expect("a statistical error");
    assert!(tc.resolved() && tc.error > 0.3 && tc.error > 20.0 * se(tc));
    assert!(!tol.resolved() && se(tol) > 0.0 && se(tol) < 0.01);
    assert!(tol.upper_limit() < 0.02, "{}", tol.upper_limit());
    assert_eq!((twenty.error, se(twenty)), (0.0, 0.0));
    assert!(se(ten) > 0.0 && se(ten) < 0.01);
    // The runs take CPU time, a prefix half of its run's.
    assert!(tc.seconds > 0.0 && (ten.seconds / twenty.seconds - 0.5).abs() < 1e-12);
}
