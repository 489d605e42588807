//! Every figure the models draw, on small quick inputs, checked through the
//! layout the plot layer records: no data point outside its plot area, no
//! label off the image, on the plot area, on another label or on the legend's
//! swatches or the colour bar. With `SHAKEN_FIGURES_DIR` set, each figure
//! is also saved there as a PNG to look at. The validation figures are drawn
//! from the bundled references, as `shaken validate` draws them; the EDMD
//! run figures (metrics, peak tracks, fluctuations) from height fields of a
//! synthetic f/2 pattern. The last tests show that the check catches a
//! point forced outside and two labels at one spot.

use shaken::analysis::grid::Grid;
use shaken::ball::figures::{
    bifurcation_density, bifurcation_figure, count_samples, map_figure, orbit_figure,
};
use shaken::ball::locate::locate;
use shaken::ball::map::{MapOptions, map};
use shaken::ball::run::trajectory;
use shaken::ball::sweep::{SweepOptions, bifurcation};
use shaken::ball::transitions::TransitionOptions;
use shaken::ball::{BallParams, Tolerances};
use shaken::cost::{self, Point};
use shaken::edmd::figures::{height_map, metrics_figure, spectrum_figure};
use shaken::edmd::fluctuations::{FluctuationOptions, Fluctuations};
use shaken::edmd::metrics::summarize;
use shaken::edmd::pattern::{Dominant, HeightFields, HeightSpectrum};
use shaken::edmd::peaks::{PeakOptions, PeakTracks};
use shaken::lattice::crystal::crystal_modes;
use shaken::lattice::dispersion::{Direction, zone_path};
use shaken::lattice::figures::{
    crystal_figure, dispersion_figure, fit_figure as lattice_fit_figure, lindemann_figure,
    melt_figure, zone_figure,
};
use shaken::lattice::fit::{fit_tracks, parse_tracks};
use shaken::lattice::spectrum::MeasuredPoint;
use shaken::lattice::structure::{MeltPoint, MeltResult};
use shaken::lattice::{LatticeParams, TimeUnit};
use shaken::output::Progress;
use shaken::output::plot::{Figure, LabelKind, Layout, Plot, Rect, Series};
use shaken::shallow::analysis::Wavelength;
use shaken::shallow::figures::{
    dispersion_figure as shallow_dispersion_figure, layer_figure, neutral_figure,
};
use shaken::shallow::linear::NeutralPoint;
use shaken::shallow::scheme::Field;
use shaken::swift_hohenberg::ShParams;
use shaken::swift_hohenberg::figures::{
    field_heatmap, fit_figure as sh_fit_figure, spectrum_figure as sh_spectrum,
};
use shaken::swift_hohenberg::fit::{FitForm, MeasuredSpectrum, fit_report};
use shaken::validate::{lattice as validate_lattice, onset, sh};

fn quiet() -> Progress {
    Progress::new(0, "", true)
}

fn check(name: &str, layout: Layout) {
    let problems = layout.problems();
    assert!(
        problems.is_empty(),
        "{name}: {} problems:\n{}",
        problems.len(),
        problems.join("\n")
    );
    assert!(!layout.plots.is_empty(), "{name}: no plot area recorded");
    assert!(
        layout.labels.iter().any(|l| l.kind == LabelKind::Tick),
        "{name}: no tick labels recorded"
    );
}

fn chart(name: &str, fig: &Figure) {
    if let Ok(dir) = std::env::var("SHAKEN_FIGURES_DIR") {
        fig.save(&std::path::Path::new(&dir).join(format!("{name}.png")))
            .unwrap();
    }
    check(name, fig.layout().unwrap());
}

fn plot(name: &str, p: &Plot) {
    if let Ok(dir) = std::env::var("SHAKEN_FIGURES_DIR") {
        p.save(&std::path::Path::new(&dir).join(format!("{name}.png")))
            .unwrap();
    }
    check(name, p.layout().unwrap());
}

fn lattice() -> LatticeParams {
    LatticeParams {
        n: 8,
        k1: 1.0,
        k2: 0.5,
        m: 1.0,
        a: 1.0,
        beta: None,
        modulation: None,
    }
}

#[test]
fn ball_figures_keep_their_layout() {
    let tol = Tolerances::default();
    for (lo, hi) in [(1.0, 11.0), (2.0, 10.0)] {
        let sweep = SweepOptions {
            gamma_min: lo,
            gamma_max: hi,
            steps: 120,
            transient: 100,
            impacts: 16,
            ..SweepOptions::default()
        };
        let samples = bifurcation(&sweep, tol, &quiet()).unwrap();
        let found = locate(
            &TransitionOptions {
                gamma_min: lo,
                gamma_max: hi,
                grid: 200,
                ..TransitionOptions::default()
            },
            tol,
            &quiet(),
        )
        .unwrap();
        let mut density = bifurcation_density(&sweep);
        count_samples(&mut density, &samples);
        let fig = bifurcation_figure(density, &found, &sweep);
        chart(&format!("bifurcation {lo}..{hi}"), &fig);
        let layout = fig.layout().unwrap();
        assert!(
            layout
                .labels
                .iter()
                .filter(|l| l.kind == LabelKind::Marker)
                .count()
                >= 3,
            "the main transitions are labelled"
        );
        assert_eq!(layout.rasters.len(), 1, "the density is one raster");
        check(&format!("bifurcation {lo}..{hi}"), layout);
    }
    let params = BallParams {
        gamma: 3.5,
        restitution: 0.0,
    };
    let rows = trajectory(params, tol, 50, 4).unwrap();
    chart("orbit", &orbit_figure(params, &rows));
    let opts = MapOptions {
        gamma_min: 1.5,
        gamma_max: 5.0,
        gamma_steps: 12,
        e_min: 0.0,
        e_max: 0.5,
        e_steps: 4,
    };
    chart(
        "map",
        &map_figure(&map(&opts, tol, &quiet()).unwrap(), &opts),
    );
}

#[test]
fn lattice_figures_keep_their_layout() {
    let p = lattice();
    let measured: Vec<MeasuredPoint> = (1..5)
        .map(|i| MeasuredPoint {
            dir: Direction::D10,
            transverse: i % 2 == 0,
            k: 0.6 * i as f64,
            f: 0.05 * i as f64,
        })
        .collect();
    chart(
        "dispersion",
        &dispersion_figure(&p, &measured, "dispersion", None),
    );
    let in_seconds = dispersion_figure(&p, &measured, "dispersion", Some(TimeUnit::Seconds));
    assert_eq!(in_seconds.y_label, "f (Hz)");
    chart("dispersion in s", &in_seconds);
    chart("zone", &zone_figure(&zone_path(&p, 60), p.a));
    // A trace that jumps, as the seed's does.
    let series = (0..400)
        .map(|i| {
            let t = i as f64 * 0.2;
            (
                t,
                0.02 + 0.01 * (t * 0.7).sin() + if i == 3 { 0.3 } else { 0.0 },
            )
        })
        .collect();
    let fig = lindemann_figure(series, 0.021, Some(0.019), Some(TimeUnit::Seconds));
    assert_eq!(fig.x_label, "t (s)");
    chart("lindemann", &fig);
    let points: Vec<MeltPoint> = (0..8)
        .map(|i| MeltPoint {
            mu: 0.02 + 0.03 * i as f64,
            gamma: 0.1,
            temperature: 0.3,
            lindemann: 0.02 * (1.0 + i as f64),
            lindemann_harmonic: Some(0.018 * (1.0 + i as f64)),
            defect_fraction: 0.01 * (i * i) as f64,
            bragg: 1.0,
            ring: 0.0,
        })
        .collect();
    let r = MeltResult {
        points,
        mu_melt: Some(0.13),
    };
    let fig = melt_figure(&r);
    assert!(
        fig.series.iter().any(|s| s.right),
        "defect fraction on its own axis"
    );
    chart("melt", &fig);
}

#[test]
fn field_maps_have_axes_a_colour_bar_and_a_whole_title() {
    // The small EDMD box of the issue: 8σ × 20σ in cells of 1σ.
    for (nx, ny) in [(8, 20), (64, 64)] {
        let field: Vec<f64> = (0..nx * ny).map(|i| ((i * 7) % 13) as f64 * 0.1).collect();
        let map = height_map(
            &field,
            (nx, ny),
            [nx as f64, ny as f64],
            "top surface - its mean, cycle 300, phase 0.25".into(),
        );
        plot(&format!("height map {nx}x{ny}"), &Plot::Map(map.clone()));
        let layout = map.layout().unwrap();
        assert!(!layout.furniture.is_empty(), "a colour bar");
        assert!(layout.labels.iter().any(|l| l.kind == LabelKind::AxisTitle));
        check(&format!("height map {nx}x{ny}"), layout);
    }
    let grid = Grid::new(32, 32, 20.0, 20.0).unwrap();
    let psi: Vec<f64> = (0..32 * 32).map(|i| (i as f64 * 0.37).sin()).collect();
    plot("sh field", &Plot::Map(field_heatmap(12.5, &psi, &grid)));
    let mut f2 = Field::flat(24, 16, 0.5, 0.5);
    f2.h.iter_mut()
        .enumerate()
        .for_each(|(i, h)| *h = 1.0 + 0.1 * (i as f64).sin());
    plot("shallow 2d", &layer_figure(&f2, &f2, 40, 2, (3.0, 0.4)));
    let f1 = Field::flat(64, 1, 0.5, 0.5);
    plot("shallow 1d", &layer_figure(&f1, &f1, 40, 2, (3.0, 0.4)));
}

#[test]
fn spectra_and_curves_keep_their_layout() {
    let k: Vec<f64> = (1..60).map(|i| i as f64 * 0.05).collect();
    let s: Vec<f64> = k
        .iter()
        .map(|k| 1.0 / (0.1 + (k - 1.0f64).powi(2)))
        .collect();
    let sp = HeightSpectrum {
        k: k.clone(),
        s: s.clone(),
        s_err: vec![0.0; k.len()],
        samples: 4,
        dk: 0.05,
        k_weighted: k.clone(),
        s_total: s.clone(),
        corr: [f64::NAN; 2],
    };
    let d = Dominant {
        k: 1.0,
        lambda: std::f64::consts::TAU,
        lambda_range: [6.0, 6.5],
        contrast: 3.0,
        band: [0.8, 1.2],
    };
    chart(
        "edmd spectrum",
        &spectrum_figure(&sp, &d, "S(k) at phase 0.25".into()),
    );
    let p = ShParams::standard(-0.1);
    chart("sh spectrum", &sh_spectrum(&k, &s, Some(&s), &p));
    let curve: Vec<NeutralPoint> = (1..30)
        .map(|i| NeutralPoint {
            k: 0.2 * i as f64,
            gamma_c: Some(2.0 + 0.01 * ((i as f64) - 12.0).powi(2)),
            subharmonic: true,
        })
        .collect();
    chart("neutral", &neutral_figure(&curve, 0.4, 0.1));
}

#[test]
fn fit_figures_keep_their_layout() {
    // `lattice fit` of the bundled μ = 0.5 peak tracks, as `validate lattice` fits them.
    let tracks = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/models/reference/lattice/mu-0.5/peaks.csv"
    );
    let text = std::fs::read_to_string(tracks).unwrap();
    let rows = parse_tracks(&text).unwrap();
    let r = fit_tracks(&rows).unwrap();
    chart("lattice fit", &lattice_fit_figure(&r));
    // The same tracks as one crystal in the periodic 160σ box.
    chart(
        "lattice fit --periodic",
        &crystal_figure(&crystal_modes(&rows, 160.0).unwrap()),
    );
    // `sh fit` of a spectrum below onset with 5% errors.
    let k: Vec<f64> = (1..80).map(|i| i as f64 * 0.025).collect();
    let s: Vec<f64> = k
        .iter()
        .map(|k| 0.2 / (0.04 + (k * k - 1.05f64 * 1.05).powi(2)))
        .collect();
    let data = MeasuredSpectrum {
        s_err: Some(s.iter().map(|s| 0.05 * s).collect()),
        k,
        s,
        mode_density: None,
    };
    let report = fit_report(&data, FitForm::Standard, None).unwrap();
    chart(
        "sh fit",
        &sh_fit_figure("runs/preonset/2.27/shells.csv", &data, &report.fit),
    );
    // `shallow dispersion`: the model's λ/h against the law over f*.
    let rows: Vec<Wavelength> = (0..7)
        .map(|i| {
            let f_star = 0.2 + 0.1 * i as f64;
            let law = 1.0 + 1.1 * f_star.powf(-1.32);
            Wavelength {
                f_star,
                gamma: 3.0,
                depth: 5.42,
                lambda_over_h: 0.8 * law,
                lambda_sigma: 0.8 * law * 5.42,
                growth_per_cycle: 0.1,
                multiplier_re: -1.2,
                multiplier_im: 0.0,
                pattern_period: Some(2),
                gamma_c: 2.3 + 0.2 * i as f64,
                lambda_c_over_h: 0.9 * law,
                law_lambda_over_h: law,
            }
        })
        .collect();
    chart(
        "shallow dispersion",
        &shallow_dispersion_figure(&rows, 3.0, 0.5),
    );
}

/// Height fields of a growing f/2 square pattern with noise: `cycles` fields
/// at phase 0 on a 40σ box of 64 × 64 cells, the pattern changing sign every
/// cycle, its squares drifting slowly so that the peaks move.
fn f2_pattern(cycles: usize) -> HeightFields {
    let (n, l) = (64, 40.0);
    let k = std::f64::consts::TAU * 4.0 / l;
    let mut height = Vec::with_capacity(n * n * cycles);
    let mut state = 12345u64;
    let mut noise = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for c in 0..cycles {
        let amplitude = 0.5 + 2.0 * (1.0 - (-(c as f64) / 8.0).exp());
        let sign = if c % 2 == 0 { 1.0 } else { -1.0 };
        let drift = 0.05 * c as f64;
        for j in 0..n {
            for i in 0..n {
                let (x, y) = (
                    (i as f64 + 0.5) * l / n as f64,
                    (j as f64 + 0.5) * l / n as f64,
                );
                let wave = (k * (x + drift)).cos() + (k * y).cos();
                height.push(5.0 + sign * amplitude * wave + 0.3 * noise());
            }
        }
    }
    let cycle = (0..cycles).map(|c| c as f64).collect();
    HeightFields::from_parts(n, n, [l, l], height, cycle, vec![0.0; cycles])
}

#[test]
fn edmd_run_figures_keep_their_layout() {
    let fields = f2_pattern(40);
    let (summary, all) = summarize(&fields, None).unwrap();
    chart("edmd metrics", &metrics_figure(&all, &summary));
    let tracks = PeakTracks::of_fields(
        &fields,
        &PeakOptions {
            from_cycle: Some(0.0),
            ..PeakOptions::default()
        },
    )
    .unwrap();
    assert!(tracks.long_tracks > 0, "tracks to draw");
    chart(
        "edmd peaks",
        &tracks.figure(format!(
            "tracks of the peaks seen in half the frames or more ({} frames)",
            tracks.frames
        )),
    );
    let f = Fluctuations::of_fields(&fields, &FluctuationOptions::default()).unwrap();
    let title = "Γ = 2.25, f* = 0.4, 32 cycles from cycle 8 at phase 0";
    chart(
        "edmd fluctuations",
        &f.spectrum_figure(format!("height structure factor, {title}")),
    );
    chart(
        "edmd autocorrelation",
        &f.autocorrelation_figure(format!(
            "modes at |k| = {:.3}/σ, {title}",
            f.peak_shell().power.k
        )),
    );
}

#[test]
fn validation_figures_keep_their_layout() {
    chart(
        "validate onset",
        &onset::figure(&onset::validate(None).unwrap()),
    );
    let (cases, refused) = validate_lattice::validate(None).unwrap();
    chart(
        "validate lattice",
        &validate_lattice::figure(&cases, &refused),
    );
    let (gc, k_pattern) = sh::onset_reference(None);
    let r = sh::validate(None, gc, k_pattern).unwrap();
    chart("validate sh spectra", &sh::spectra_figure(&r));
    chart(
        "validate sh s_max",
        &sh::s_max_figure(&r).expect("the bundles have fits to draw S_max from"),
    );
}

#[test]
fn cost_curves_are_sorted_and_keep_zero_errors() {
    // Points in sweep order, zig-zagging in time, one with error 0.
    let points: Vec<Point> = [(1e-3, 3e-2), (4e-3, 2e-4), (2e-3, 4e-3), (8e-3, 0.0)]
        .into_iter()
        .map(|(seconds, error)| Point {
            curve: "dt".into(),
            setting: seconds,
            error,
            stat: None,
            seconds,
        })
        .collect();
    let fig = cost::figure(&points, "cost", "wall time (s)");
    let xs: Vec<f64> = fig.series[0].points.iter().map(|p| p.0).collect();
    assert!(xs.windows(2).all(|w| w[0] <= w[1]), "joined in time order");
    let layout = fig.layout().unwrap();
    assert!(
        layout.labels.iter().any(|l| l.text.contains("axis floor")),
        "the zero error is named in the legend"
    );
    // Four points drawn: three dots and the floor triangle (plus line vertices).
    assert!(layout.points.len() >= 4);
    for l in layout.labels.iter().filter(|l| l.kind == LabelKind::Tick) {
        assert!(!l.text.contains("e-"), "tick {:?} is a round value", l.text);
    }
    check("cost", layout);
}

#[test]
fn cost_points_with_statistical_errors_get_bars_and_upper_limits() {
    // Three resolved points (error above twice its statistical error) and two
    // that are not; the unresolved ones are drawn at error + 2 SE, as limits.
    let p = |seconds: f64, error: f64, stat: f64| Point {
        curve: "t_c".into(),
        setting: seconds,
        error,
        stat: Some(stat),
        seconds,
    };
    let points = vec![
        p(1.0, 0.5, 0.01),
        p(2.0, 0.08, 0.003),
        p(4.0, 0.01, 0.003),
        p(8.0, 0.002, 0.002),
        p(3.0, 0.001, 0.004),
    ];
    assert_eq!(points.iter().filter(|p| p.resolved()).count(), 3);
    let fig = cost::figure(&points, "cost with statistics", "CPU time of a run (s)");
    assert_eq!(fig.series.len(), 2);
    let (line, limits) = (&fig.series[0], &fig.series[1]);
    assert_eq!(line.points, vec![(1.0, 0.5), (2.0, 0.08), (4.0, 0.01)]);
    assert_eq!(line.y_err, vec![0.01, 0.003, 0.003]);
    let at: Vec<(f64, f64)> = points[3..]
        .iter()
        .map(|p| (p.seconds, p.upper_limit()))
        .collect();
    assert_eq!(limits.points, vec![at[1], at[0]], "in time order");
    assert!((at[1].1 - 0.009).abs() < 1e-15 && (at[0].1 - 0.006).abs() < 1e-15);
    let layout = fig.layout().unwrap();
    assert!(
        layout
            .labels
            .iter()
            .any(|l| l.kind == LabelKind::Legend && l.text.contains("not resolved")),
        "the upper limits are named in the legend"
    );
    // Line vertices, dots, bar ends and two points per limit.
    assert!(
        layout.points.len() >= 3 + 3 + 6 + 4,
        "{}",
        layout.points.len()
    );
    chart("cost-stat", &fig);
}

#[test]
fn a_point_outside_and_overlapping_labels_are_caught() {
    let mut fig = Figure::new("bad", "x", "y");
    fig.push(Series::dots("a", vec![(0.0, 0.0), (1.0, 1.0)], 0, 3));
    let good = fig.layout().unwrap();
    assert!(good.problems().is_empty(), "{:?}", good.problems());

    let mut outside = good.clone();
    let plot = outside.plots[0];
    outside.points.push((plot.x1 + 3, plot.y0));
    let p = outside.problems();
    assert!(
        p.iter().any(|m| m.contains("outside the plot area")),
        "{p:?}"
    );

    let mut stacked = good.clone();
    let first = stacked.labels[0].clone();
    stacked.labels.push(first);
    let p = stacked.problems();
    assert!(p.iter().any(|m| m.contains("overlap")), "{p:?}");

    let mut on_data = good.clone();
    let inside = Rect::at(plot.x0 + 10, plot.y0 + 10, 30, 12);
    on_data.label("on the data", inside, LabelKind::Legend);
    assert!(
        on_data
            .problems()
            .iter()
            .any(|m| m.contains("on the plot area"))
    );

    let mut cut = good;
    let w = cut.size.0 as i32;
    cut.label("cut off", Rect::at(w - 10, 2, 40, 12), LabelKind::Marker);
    assert!(cut.problems().iter().any(|m| m.contains("cut off")));
}

#[test]
fn the_old_layout_defects_would_be_caught() {
    // A fixed range that leaves data outside: lines are clipped, dots outside
    // are not drawn, so nothing lands outside the plot area.
    let mut fig = Figure::new("clipped", "x", "y");
    fig.y_range = Some((0.0, 1.0));
    fig.push(Series::line("jump", vec![(0.0, 0.5), (1.0, 5.0), (2.0, 0.5)], 0).with_dots(3));
    check("clipped", fig.layout().unwrap());
    // Many markers close together still get labels that keep apart.
    let mut fig = Figure::new("markers", "x", "y");
    fig.push(Series::line("a", vec![(0.0, 0.0), (1.0, 1.0)], 0));
    for i in 0..12 {
        fig.markers.push(shaken::output::plot::Marker {
            x: 0.95 + 0.005 * i as f64,
            label: format!("transition {i}"),
            color: 1,
            height: 1.0,
            legend: None,
        });
    }
    check("markers", fig.layout().unwrap());
}
