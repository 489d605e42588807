//! `shaken validate …`: reduced models against the bundled EDMD reference runs.

use super::Global;
use anyhow::Result;
use clap::Subcommand;
use shaken::scene::RunReport;
use shaken::validate::{ball, figure1, lattice, onset, sh, shallow};
use std::path::PathBuf;

/// Validation subcommands.
#[derive(Debug, Subcommand)]
pub enum Cmd {
    /// The seven patterns of Bizon et al.'s Figure 1 on the bundled full-size
    /// EDMD runs: kind, period and wavelength against the published ones, PASS
    /// or FAIL per panel; exits non-zero on a FAIL or a case not bundled.
    ///
    /// Criterion per panel: the measured kind is the published one; so is the
    /// period (the pattern's, from band-limited correlations 1, 2, 4 cycles
    /// apart; for a flat layer the period of its flights); and, for the f/2
    /// patterns, the law λ/h = 1 + 1.1 f*^-1.32 lies within the box's resolution
    /// of the measured wavelength (f/4 panels: printed, not judged).
    #[command(verbatim_doc_comment)]
    Figure1 {
        /// One JSON object per panel, one per line.
        #[arg(long)]
        json: bool,
        /// Directory of the bundles (default: models/reference/figure1).
        #[arg(long)]
        reference: Option<PathBuf>,
    },
    /// The onset of patterns with and without friction on the bundled EDMD
    /// sweeps (f* = 0.4, 50σ box, Γ up then down in steps of 0.1): Γc of each
    /// leg from a hockey-stick fit of the top surface's height variance,
    /// the hysteresis between the legs, PASS or FAIL per sweep; exits
    /// non-zero on a FAIL or a sweep not bundled.
    ///
    /// Criterion: the up leg's Γc within ±0.15 of the published onset (2.5
    /// with friction, 1.9 without; Moon, Swift & Swinney 2004). The
    /// hysteresis Γc(up) − Γc(down) is reported, not judged.
    #[command(verbatim_doc_comment)]
    Onset {
        /// One JSON object: {"friction": {...}, "frictionless": {...}}.
        #[arg(long)]
        json: bool,
        /// Directory of the sweeps (default: models/reference/onset).
        #[arg(long)]
        reference: Option<PathBuf>,
        /// Figure of the variance against Γ with the fits (PNG).
        #[arg(long, default_value = "onset.png")]
        png: PathBuf,
        #[command(flatten)]
        svg: super::SvgArg,
    },
    /// The oscillon lattice against the bundled EDMD square patterns (Γ = 3,
    /// f* = 0.25; a 160σ box, one run per grain friction, and μ = 0.5 in a
    /// 170σ box): each periodic bundle's peak tracks analysed as one crystal
    /// in its box, PASS or FAIL per bundle; exits non-zero on a FAIL.
    ///
    /// Criteria for a crystal: the peaks' four-fold bond order ψ4 > 0.8
    /// (square); the modes' variances follow springs K1, K2 with white
    /// detection noise (χ²/dof ≤ 2); the fitted springs give the measured
    /// Lindemann ratio within ±20%; the modes' autocorrelations follow damped
    /// oscillators of the springs in one bath (χ²/dof ≤ 2); and the lattice
    /// model run with those springs and that bath (temperature from the mode
    /// variances, damping from the autocorrelations, the detection noise
    /// added), measured the same way, gives the Lindemann ratio within ±20%
    /// and √(K1/m) within ±5%. Bundles that are no single crystal are
    /// reported by their defects and the Lindemann ratio of their lasting
    /// peaks. Over all bundles: the largest square crystal has 8 × 8 sites
    /// or more (size); and the lattice model in the measured bath melts
    /// (Lindemann ratio 0.1) within ±0.05 of the friction where the 160σ
    /// series' lasting peaks do (melting). Reported: f_BZ/f beside the
    /// experiments' f/20 and K2/K1.
    #[command(verbatim_doc_comment)]
    Lattice {
        /// One JSON object per bundle, one per line, then one of the
        /// melting and size verdicts.
        #[arg(long)]
        json: bool,
        /// Directory of the bundles (default: models/reference/lattice).
        #[arg(long)]
        reference: Option<PathBuf>,
        /// Figure of the Lindemann ratio against friction (PNG).
        #[arg(long, default_value = "lattice-lindemann.png")]
        png: PathBuf,
        #[command(flatten)]
        svg: super::SvgArg,
    },
    /// The stochastic Swift–Hohenberg model against the noisy waves of the
    /// bundled EDMD layers below onset (100σ box, μ = 0.5, f* = 0.4, h = 5.42σ,
    /// one run per Γ, or several seeds combined): fits of S(k), the onset
    /// they extrapolate to, the scaling of the peak, the decay of its modes
    /// and a linear SH run with the fitted parameters, PASS, FAIL or MISSING
    /// per criterion; exits non-zero unless all pass.
    ///
    /// Criteria: S at the peak shell within 5% at every Γ (with the cycles
    /// that would take); each fit χ²/dof ≤ 2 over 0.5 k0 < k < 1.5 k0; ε'(Γ)
    /// a line whose root is within ±0.05 of the onset sweep's Γc; S_max ∝ δ^γ with
    /// γ = −1 ± 0.15 and the width ∝ δ^ν with ν = 0.5 ± 0.1; k0 within one
    /// k-shell of the pattern's wavenumber just above onset; the decay rates
    /// r = |ε|/τ0 with one τ0; the SH run matching the EDMD shells (χ²/dof ≤ 2).
    #[command(verbatim_doc_comment)]
    Sh {
        /// One JSON object with every Γ's fits and the verdicts.
        #[arg(long)]
        json: bool,
        /// Directory of the bundles (default: models/reference/preonset).
        #[arg(long)]
        reference: Option<PathBuf>,
        /// Figure of the EDMD S(k) with the fitted curves (PNG).
        #[arg(long, default_value = "sh-spectra.png")]
        png: PathBuf,
        #[command(flatten)]
        svg: super::SvgArg,
        /// Figure of S_max against δ on log axes with the fitted exponent (PNG).
        #[arg(long, default_value = "sh-smax.png")]
        smax_png: PathBuf,
        /// The S_max figure as SVG, with its PNG.
        #[arg(long, value_name = "PATH")]
        smax_svg: Option<PathBuf>,
    },
    /// The layer's take-off phase and flight time against the inelastic ball.
    Ball {
        /// Print the rows as JSON.
        #[arg(long)]
        json: bool,
        /// Reference directory (default: the reference compiled into the binary,
        /// a copy of models/reference/edmd-ball; with --regenerate, that directory).
        #[arg(long)]
        reference: Option<PathBuf>,
        /// Re-run the EDMD reference (minutes) before comparing.
        #[arg(long)]
        regenerate: bool,
    },
    /// The shallow-layer model against the bundled EDMD runs: its onset at
    /// f* = 0.4 with μ = 0.5 and μ = 0 against both legs of the onset sweeps,
    /// and its wavelength and pattern period at the f/2 cases of Figure 1
    /// (a, b, cd) and at the strip runs (models/reference/shallow), PASS or
    /// FAIL per row; exits non-zero on a FAIL.
    ///
    /// Criterion: onset within ±0.1 of each EDMD leg's; the run's stripe
    /// count the same in its window's fields (once per pattern period), λ/h
    /// within ±10% of the layer's, the pattern period the layer's (a run whose count moved is
    /// reported, not judged, when a steady run at its f* is bundled). The law
    /// λ/h = 1 + 1.1 f*^-1.32 and the earlier case-b spectrum are reported,
    /// not judged.
    #[command(verbatim_doc_comment)]
    Shallow {
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
        /// Figure of λ/h against f* (EDMD, model, law) as PNG; it (or --svg)
        /// also runs the model's saturated pattern at each row (seconds each).
        #[arg(long)]
        png: Option<PathBuf>,
        #[command(flatten)]
        svg: super::SvgArg,
        /// Reference directory holding scene.toml and height_spectrum.csv, as
        /// `shaken edmd run` then `shaken edmd pattern` leave them (default: the
        /// reference compiled into the binary, a copy of models/reference/edmd-bizon-b).
        #[arg(long)]
        reference: Option<PathBuf>,
    },
}

/// Runs a validation subcommand.
pub fn run(cmd: Cmd, g: Global) -> Result<()> {
    match cmd {
        Cmd::Figure1 { json, reference } => {
            let rows = figure1::validate(reference.as_deref()).map_err(|e| anyhow::anyhow!(e))?;
            print_figure1(&rows, json)?;
            let failed = rows.iter().filter(|r| !r.pass).count();
            if failed > 0 {
                anyhow::bail!("figure1: {failed} of {} panels FAIL", rows.len());
            }
            Ok(())
        }
        Cmd::Onset {
            json,
            reference,
            png,
            svg,
        } => {
            let figures = svg.checked(Some(png), &[])?;
            let onsets = onset::validate(reference.as_deref()).map_err(|e| anyhow::anyhow!(e))?;
            print_onset(&onsets, json)?;
            let fig = onset::figure(&onsets);
            for path in &figures {
                fig.save(path)?;
                eprintln!("wrote {}", path.display());
            }
            let failed: Vec<&str> = onsets
                .iter()
                .filter(|o| !o.pass)
                .map(|o| o.sweep.name)
                .collect();
            if !failed.is_empty() {
                anyhow::bail!("onset: FAIL for {}", failed.join(", "));
            }
            Ok(())
        }
        Cmd::Lattice {
            json,
            reference,
            png,
            svg,
        } => {
            let figures = svg.checked(Some(png), &[])?;
            let (cases, refused) =
                lattice::validate(reference.as_deref()).map_err(|e| anyhow::anyhow!(e))?;
            let melting = print_lattice(&cases, &refused, json)?;
            let fig = lattice::figure(&cases, &refused);
            for path in &figures {
                fig.save(path)?;
                eprintln!("wrote {}", path.display());
            }
            let mut failed: Vec<String> = cases
                .iter()
                .filter(|c| !c.pass)
                .map(|c| format!("μ = {}{}", c.mu, box_label(c.series, c.box_side)))
                .collect();
            if lattice::largest_crystal(&cases).is_none_or(|c| c.sites < lattice::CRYSTAL_SITES_MIN)
            {
                failed.push("size".into());
            }
            if !melting {
                failed.push("melting".into());
            }
            if !failed.is_empty() {
                anyhow::bail!("lattice: FAIL for {}", failed.join(", "));
            }
            Ok(())
        }
        Cmd::Sh {
            json,
            reference,
            png,
            svg,
            smax_png,
            smax_svg,
        } => {
            super::figure_kinds(
                "--smax-png",
                Some(&smax_png),
                "--smax-svg",
                smax_svg.as_deref(),
            )?;
            let smax = [Some(smax_png), smax_svg];
            let smax: Vec<PathBuf> = smax.into_iter().flatten().collect();
            let figures = svg.checked(
                Some(png),
                &smax.iter().map(|p| Some(p.as_path())).collect::<Vec<_>>(),
            )?;
            let (gc, k_pattern) = sh::onset_reference(None);
            let r = sh::validate(reference.as_deref(), gc, k_pattern)
                .map_err(|e| anyhow::anyhow!(e))?;
            if json {
                println!("{}", serde_json::to_string_pretty(&r)?);
            } else {
                for line in r.lines() {
                    println!("{line}");
                }
            }
            let fig = sh::spectra_figure(&r);
            for path in &figures {
                fig.save(path)?;
                eprintln!("wrote {}", path.display());
            }
            match sh::s_max_figure(&r) {
                Some(f) => {
                    for path in &smax {
                        f.save(path)?;
                        eprintln!("wrote {}", path.display());
                    }
                }
                None => eprintln!(
                    "not written: {} (no onset, extrapolated or measured, to measure δ from)",
                    smax.iter()
                        .map(|p| p.display().to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            }
            if !r.pass {
                anyhow::bail!("sh: a criterion FAILs or is MISSING");
            }
            Ok(())
        }
        Cmd::Shallow {
            json,
            png,
            svg,
            reference,
        } => {
            let figures = svg.checked(png, &[])?;
            let r = shallow::validate(reference.as_deref(), !figures.is_empty())
                .map_err(|e| anyhow::anyhow!(e))?;
            if json {
                println!("{}", serde_json::to_string_pretty(&r)?);
            } else {
                print_shallow(&r);
            }
            if !figures.is_empty() {
                let fig = shallow::figure(&r).map_err(|e| anyhow::anyhow!(e))?;
                for path in &figures {
                    fig.save(path)?;
                    eprintln!("wrote {}", path.display());
                }
            }
            if !r.pass {
                anyhow::bail!("shallow: a row FAILs");
            }
            Ok(())
        }
        Cmd::Ball {
            json,
            reference,
            regenerate,
        } => {
            let reference = match (reference, regenerate) {
                (None, true) => Some(PathBuf::from("models/reference/edmd-ball")),
                (r, _) => r,
            };
            if regenerate && let Some(dir) = &reference {
                for f in ball::regenerate(dir, g.quiet).map_err(|e| anyhow::anyhow!(e))? {
                    eprintln!("wrote {}", f.display());
                }
                let f = ball::regenerate_doubling(dir, g.quiet).map_err(|e| anyhow::anyhow!(e))?;
                eprintln!("wrote {}", f.display());
            }
            let rows = ball::compare(reference.as_deref()).map_err(|e| anyhow::anyhow!(e))?;
            if json {
                let d = ball::doubling_of(reference.as_deref()).map_err(|e| anyhow::anyhow!(e))?;
                let v = serde_json::json!({ "rows": rows, "doubling": d });
                println!("{}", serde_json::to_string_pretty(&v)?);
                if rows.iter().any(|r| !r.pass) {
                    anyhow::bail!("ball: a row FAILs");
                }
                return Ok(());
            }
            println!(
                "{:>5} {:>6} {:>4} {:>7} {:>15} {:>6} {:>15} {:>6} {:>8} {:>11}  verdict",
                "Γ",
                "period",
                "rank",
                "flights",
                "take-off layer",
                "ball",
                "flight layer",
                "ball",
                "Δflight",
                "flights/cyc"
            );
            for r in &rows {
                println!(
                    "{:>5.2} {:>6} {:>4} {:>7} {:>7.3} ± {:<5.3} {:>6.3} {:>7.3} ± {:<5.3} {:>6.3} {:>+8.3} {:>6.2}/{:.2}  {}",
                    r.gamma,
                    if r.ball_period_cycles > 0 {
                        r.ball_period_cycles.to_string()
                    } else {
                        "aper.".to_string()
                    },
                    format!("{}/{}", r.rank, r.ranks),
                    r.flights,
                    r.layer_takeoff,
                    r.layer_takeoff_sd,
                    r.ball_takeoff,
                    r.layer_flight,
                    r.layer_flight_sd,
                    r.ball_flight,
                    r.layer_flight - r.ball_flight,
                    r.layer_flights_per_cycle,
                    r.ball_flights_per_cycle,
                    if r.pass {
                        "PASS".to_string()
                    } else {
                        format!("FAIL: {}", r.failures.join("; "))
                    }
                );
            }
            println!(
                "phases and flight times in cycles; period: the ball's, in cycles; layer: mean ± sd\n\
                 rank k/p: the ball's k-th shortest of its p flights per period against the k-th \
                 of p equal groups\nof the layer's flights (take-off at cycle {}.. of each run) \
                 sorted by flight time; flights/cyc: layer/ball",
                ball::TRANSIENT
            );
            println!(
                "criterion: same flights per cycle (±{}), for two flights per period {:.0}% of \
                 consecutive flights alternating; take-off {:+.2}..{:+.2} and flight {:+.2}..{:+.2} \
                 cycles from the ball's (the layer dilates: the seed's MD at Γ = 3 leaves 0.10 \
                 later and flies 0.20 shorter; bounds twice that, a few standard errors the other way)",
                ball::RATE_TOLERANCE,
                100.0 * ball::ALTERNATION,
                -ball::TAKEOFF_EARLIER,
                ball::TAKEOFF_LATER,
                -ball::FLIGHT_SHORTER,
                ball::FLIGHT_LONGER
            );
            let d = ball::doubling_of(reference.as_deref()).map_err(|e| anyhow::anyhow!(e))?;
            let (first, last) = (
                d.points.first().map_or(f64::NAN, |p| p.gamma),
                d.points.last().map_or(f64::NAN, |p| p.gamma),
            );
            println!(
                "layer's period doubling (reported, not judged): Γ_pd = {:.3} ± {:.3} from the gap \
                 between consecutive flights, gap² linear in Γ where the gap is {} cycles or more \
                 (sweep {first:.2}..{last:.2}; period one up to Γ = {:.2}); the ball's is {:.4}",
                d.gamma_pd,
                d.gamma_pd_err,
                ball::DOUBLING_GAP,
                d.last_single,
                d.ball_gamma_pd
            );
            let failed = rows.iter().filter(|r| !r.pass).count();
            if failed > 0 {
                anyhow::bail!("ball: {failed} of {} rows FAIL", rows.len());
            }
            Ok(())
        }
    }
}

fn print_figure1(rows: &[figure1::Row], json: bool) -> Result<()> {
    if json {
        for r in rows {
            println!("{}", serde_json::to_string(r)?);
        }
        return Ok(());
    }
    println!(
        "{:<4} {:>5} {:>5} {:>6} {:<32} {:<10} {:>6} {:>6} {:>11} {:>6}  verdict",
        "case", "Γ", "f*", "cycles", "published", "measured", "period", "λ/h", "resolution", "law"
    );
    for r in rows {
        let p = &r.panel;
        let period = r
            .measured_period
            .map_or("none".to_string(), |n| n.to_string());
        let (lh, range) = match (r.lambda_over_h, r.lambda_over_h_range) {
            (Some(v), Some([lo, hi])) => (format!("{v:.3}"), format!("{lo:.2}..{hi:.2}")),
            _ => ("-".into(), "-".into()),
        };
        let law = if r.lambda_judged {
            format!("{:.3}", r.law_lambda_over_h)
        } else {
            format!("({:.2})", r.law_lambda_over_h)
        };
        println!(
            "{:<4} {:>5} {:>5} {:>6} {:<32} {:<10} {:>6} {:>6} {:>11} {:>6}  {}",
            p.case,
            p.gamma,
            p.f_star,
            r.cycles.map_or("-".into(), |c| c.to_string()),
            if p.pattern == "flat" {
                format!("{}, layer period {}", p.described, p.period)
            } else {
                format!("{}, f/{}", p.described, p.period)
            },
            r.measured_pattern.as_deref().map_or("-".to_string(), |m| {
                format!("{m}{}", if r.stationary == Some(false) { "*" } else { "" })
            }),
            period,
            lh,
            range,
            law,
            if r.pass {
                "PASS".to_string()
            } else {
                format!("FAIL: {}", r.failures.join("; "))
            }
        );
    }
    println!(
        "criterion: measured kind and period = published; for f/2 panels the law \
         1 + 1.1 f*^-1.32 within the box's resolution of λ/h (law in parentheses: not judged)"
    );
    if rows.iter().any(|r| r.stationary == Some(false)) {
        println!(
            "* not stationary over the second half of the run: its rms still growing, or \
             a mean Q2/Q4/Q6 changing by more than 0.1 between the window's halves"
        );
    }
    Ok(())
}

/// " (170σ box)" for a bundle outside the friction series.
fn box_label(series: bool, side: Option<f64>) -> String {
    match (series, side) {
        (false, Some(l)) => format!(" ({l}σ box)"),
        (false, None) => " (open patch)".into(),
        (true, _) => String::new(),
    }
}

/// Prints the lattice verdicts; returns whether the melting verdict passes.
fn print_lattice(
    cases: &[lattice::LatticeCase],
    refused: &[lattice::Refused],
    json: bool,
) -> Result<bool> {
    let (model_mu, model_top) = lattice::model_melting();
    let edmd_mu = lattice::melting_mu(cases, refused);
    let agree = lattice::melting_agrees(model_mu, edmd_mu);
    if json {
        for c in cases {
            println!("{}", serde_json::to_string(c)?);
        }
        for r in refused {
            println!("{}", serde_json::to_string(r)?);
        }
        println!(
            "{}",
            serde_json::json!({
                "melting_mu": edmd_mu,
                "melting_mu_model": model_mu,
                "lindemann_model_max": model_top,
                "melting_agrees": agree,
                "largest_crystal_sites": lattice::largest_crystal(cases).map(|c| c.sites),
            })
        );
        return Ok(agree);
    }
    let verdict = |ok: bool| if ok { "PASS" } else { "FAIL" };
    let order = |o: Option<lattice::FrameOrder>| {
        o.map_or(String::new(), |o| {
            format!(
                "; frames: {:.1} peaks, {:.1}% with ≠ 4 neighbours, frame ψ4 {:.3}",
                o.peaks,
                100.0 * o.defect_fraction,
                o.psi4
            )
        })
    };
    for c in cases {
        println!(
            "μ = {}{}: {} frames every {} cycles, {} sites, a = {:.2}σ, {}",
            c.mu,
            box_label(c.series, c.box_side),
            c.frames,
            c.frame_cycles,
            c.sites,
            c.lattice_constant,
            c.analysis
        );
        println!(
            "  {}  square     ψ4 {:.3} (ψ6 {:.3}) > {}{}",
            verdict(c.square),
            c.psi4,
            c.psi6,
            lattice::PSI4_MIN,
            order(c.order)
        );
        if let Some(x) = &c.crystal {
            println!(
                "  {}  springs    mode variances against T/κ + noise: χ²/dof {:.2} ≤ {} (K1/T {:.4}/σ², K2/K1 {:.3}, noise {:.4} σ², crystal ({}, {}))",
                verdict(c.dispersion),
                c.chi2_dof.unwrap_or(f64::NAN),
                lattice::CHI2_MAX,
                x.k1_over_t,
                c.k2_over_k1.unwrap_or(f64::NAN),
                x.noise_variance,
                x.cell[0],
                x.cell[1]
            );
            let model = c.lindemann_model.unwrap_or(f64::NAN);
            println!(
                "  {}  Lindemann  EDMD {:.5}, fitted springs {:.5} ({:+.1}%, within ±{}%; {:.5} without the detection noise; melting at {})",
                verdict(c.lindemann.unwrap_or(false)),
                c.lindemann_edmd,
                model,
                100.0 * (model / c.lindemann_edmd - 1.0),
                100.0 * lattice::LINDEMANN_TOLERANCE,
                x.lindemann_intrinsic,
                lattice::LINDEMANN_MELT
            );
            match x.dynamics {
                Some(d) => {
                    println!(
                        "  {}  bath       damped oscillators of the springs in one bath: χ²/dof {:.2} ≤ {} over {} lags of every mode; √(K1/m) {:.4} ± {:.4} rad/cycle, damping {:.4} ± {:.4}/cycle",
                        verdict(c.bath.unwrap_or(false)),
                        d.chi2_dof,
                        lattice::CHI2_MAX,
                        d.points,
                        d.omega,
                        d.omega_err,
                        d.damping,
                        d.damping_err
                    );
                    println!(
                        "        reported   f_BZ/f {:.4} ± {:.4} (experiments about {}); quality factor √(K1/m)/damping {:.2}; least autocorrelation {:+.2}",
                        d.f_bz,
                        d.f_bz_err,
                        lattice::F_BZ_EXPERIMENT,
                        d.omega / d.damping,
                        x.autocorrelation_min
                    );
                }
                None => println!(
                    "  {}  bath       too few frames for the oscillator fit",
                    verdict(false)
                ),
            }
            if let (Some(m), Some(d)) = (&x.model, x.dynamics) {
                let (omega, omega_err, rate) =
                    m.dynamics.map_or((f64::NAN, f64::NAN, f64::NAN), |md| {
                        (md.omega, md.omega_err, md.omega * md.omega / md.damping)
                    });
                println!(
                    "  {}  model      the lattice model with these springs and this bath ({} sites, {} frames, \
                     damping {:.4}/cycle, T = K1/(K1/T)), measured alike: Lindemann {:.5} ({:+.1}% of EDMD, within ±{}%), \
                     √(K1/m) {:.4} ± {:.4} ({:+.1}%, within ±{}%); its springs χ²/dof {:.2}, bath χ²/dof {}\n\
                     \x20       reported   the overdamped rate K1/(mγ): model {:.4}, EDMD {:.4}/cycle ({:+.1}%)",
                    verdict(c.predicted.unwrap_or(false)),
                    m.sites,
                    m.frames,
                    m.damping,
                    m.lindemann,
                    100.0 * (m.lindemann / c.lindemann_edmd - 1.0),
                    100.0 * lattice::LINDEMANN_TOLERANCE,
                    omega,
                    omega_err,
                    100.0 * (omega / d.omega - 1.0),
                    100.0 * lattice::FREQUENCY_TOLERANCE,
                    m.chi2_dof,
                    m.dynamics
                        .map_or("-".into(), |md| format!("{:.2}", md.chi2_dof)),
                    rate,
                    d.omega * d.omega / d.damping,
                    100.0 * (rate * d.damping / (d.omega * d.omega) - 1.0)
                );
            }
        } else {
            println!(
                "  {}  [11] T     f_BZ/f {} with χ²/dof {} over {} points, {} within a bin of Nyquist ({:.3} f); Lindemann {:.5}; relaxation 1/e {} cycles, min C(t) {:+.2}",
                verdict(c.dispersion),
                match (c.f_bz_over_f, c.f_bz_err) {
                    (Some(f), Some(e)) => format!("{f:.4} ± {e:.4}"),
                    _ => "-".into(),
                },
                c.chi2_dof.map_or("-".into(), |x| format!("{x:.1}")),
                c.points,
                c.at_nyquist,
                c.nyquist,
                c.lindemann_edmd,
                c.relaxation_cycles
                    .map_or("longer".into(), |t| format!("{t}")),
                c.autocorrelation_min
            );
        }
    }
    for r in refused {
        println!(
            "μ = {}{}: not one crystal (judged by the melting verdict): {}{}{}",
            r.mu,
            box_label(r.series, r.box_side),
            r.reason,
            order(r.order),
            r.lindemann_sites.map_or(String::new(), |(n, g)| format!(
                "; Lindemann ratio of the {n} lasting peaks {g:.5}"
            ))
        );
    }
    println!(
        "melting: the lasting peaks' Lindemann ratio reaches {} at μ = {} (ln γ interpolated \
         linearly in μ between the bundles that bracket it; MD of Goldman et al.: μ ≈ 0.1)",
        lattice::LINDEMANN_MELT,
        edmd_mu.map_or("- (not bracketed)".into(), |m| format!("{m:.3}"))
    );
    match lattice::largest_crystal(cases) {
        Some(c) => println!(
            "{}  size       the largest square crystal, μ = {}{}, has {} sites (≥ {}, 8 × 8)",
            verdict(c.sites >= lattice::CRYSTAL_SITES_MIN),
            c.mu,
            box_label(c.series, c.box_side),
            c.sites,
            lattice::CRYSTAL_SITES_MIN
        ),
        None => println!(
            "{}  size       no square crystal (≥ {} sites, 8 × 8, wanted)",
            verdict(false),
            lattice::CRYSTAL_SITES_MIN
        ),
    }
    println!(
        "{}  melting    the lattice model in the measured bath (`lattice melt`: the crystals' damping and K1/T, \
         ln γ and ln T linear in μ) reaches {} at μ = {} (largest ratio {:.4} over 0 ≤ μ ≤ 0.6), EDMD at μ = {} \
         — within ±{} of each other",
        verdict(agree),
        lattice::LINDEMANN_MELT,
        model_mu.map_or("- (never)".into(), |m| format!("{m:.3}")),
        model_top,
        edmd_mu.map_or("-".into(), |m| format!("{m:.3}")),
        lattice::MELTING_TOLERANCE
    );
    println!(
        "criteria: a crystal (periodic box) is square (ψ4 > {}), its mode variances follow springs \
         K1, K2 with white detection noise (χ²/dof ≤ {}), the fitted springs give the measured \
         Lindemann ratio within ±{}%, its modes' autocorrelations follow damped oscillators of the springs in one bath \
         (χ²/dof ≤ {}), and the lattice model with those springs and that bath, measured alike, gives the Lindemann \
         ratio within ±{}% and √(K1/m) within ±{}%; an open patch is square and its [11] transverse branch is resolved and \
         follows f_BZ |sin(ka/(2√2))| (χ²/dof ≤ {}); the largest square crystal has ≥ {} sites; the model melts within \
         ±{} of the friction series' melting",
        lattice::PSI4_MIN,
        lattice::CHI2_MAX,
        100.0 * lattice::LINDEMANN_TOLERANCE,
        lattice::CHI2_MAX,
        100.0 * lattice::LINDEMANN_TOLERANCE,
        100.0 * lattice::FREQUENCY_TOLERANCE,
        lattice::CHI2_MAX,
        lattice::CRYSTAL_SITES_MIN,
        lattice::MELTING_TOLERANCE
    );
    Ok(agree)
}

fn print_shallow(r: &shallow::Report) {
    let verdict = |ok: bool| if ok { "PASS" } else { "FAIL" };
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
    println!(
        "onset at f* = {} (calibration: ν̂ on the frictionless onset, slip on the frictional one)",
        shallow::ONSET_F_STAR
    );
    println!(
        "{:<13} {:<5} {:>4} {:>16} {:>8} {:>8}  verdict",
        "sweep", "leg", "μ", "EDMD Γc", "model", "Δ"
    );
    for o in &r.onsets {
        println!(
            "{:<13} {:<5} {:>4} {:>16} {:>8.3} {:>8}  {}",
            o.sweep,
            o.leg,
            o.mu,
            match (o.edmd_gamma_c, o.edmd_err) {
                (Some(g), Some(e)) => format!("{g:.3} ± {e:.3}"),
                _ => "not bundled".to_string(),
            },
            o.model_gamma_c,
            opt(o.edmd_gamma_c.map(|e| o.model_gamma_c - e)),
            verdict(o.pass)
        );
    }
    println!(
        "wavelength and period at the f/2 cases of Figure 1 and the strips (μ = {}; a case is judged on \
         the strip at its drive where one is bundled, its 100σ square shown beside; model: fastest \
         mode at the run's Γ, K̂ calibrated on case b's square; sat.: its saturated pattern in 1D, over \
         three seeds; n: the run's stripes (its dominant shell k L/2π in a square) over its window, \
         once per pattern period)",
        shallow::MU_ROUGH
    );
    let period = |p: Option<u64>| p.map_or("none".to_string(), |p| format!("f/{p}"));
    let spread = |v: &[f64]| {
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if v.is_empty() {
            "-".to_string()
        } else {
            format!("{lo:.2}..{hi:.2}")
        }
    };
    println!(
        "{:<16} {:<24} {:>9} {:>4} {:>5} {:>7} {:>11} {:>5} {:>7} {:>7} {:>19} {:>10} {:>7} {:>7} {:>6} {:>6}  verdict",
        "run",
        "judged on",
        "box σ",
        "Γ",
        "f*",
        "EDMD",
        "resolution",
        "n",
        "model",
        "Δ",
        "100σ square",
        "sat.",
        "λc/h",
        "law",
        "EDMD",
        "model"
    );
    for w in &r.wavelengths {
        let [lo, hi] = w.edmd_lambda_over_h_range;
        let counted = if w.source == "strip" {
            "stripes"
        } else {
            "shell"
        };
        let count = w.shells.map_or("none".to_string(), |c| c.describe());
        let verdict = match (&w.standing, w.verdict()) {
            (shallow::Standing::Unsettled { judged_on }, _) => format!(
                "reported, not judged: not stationary ({counted} {count}); f* {} judged on {judged_on}",
                w.f_star
            ),
            (_, Some(true)) => "PASS".to_string(),
            _ if !w.steady => format!("FAIL: not stationary ({counted} {count})"),
            _ => {
                let mut why = Vec::new();
                if !w.lambda_pass {
                    why.push("λ");
                }
                if !w.period_pass {
                    why.push("period");
                }
                format!("FAIL: {}", why.join(", "))
            }
        };
        println!(
            "{:<16} {:<24} {:>9} {:>4} {:>5} {:>7.3} {:>11} {:>5} {:>7.3} {:>+6.0}% {:>19} {:>10} {:>7.3} {:>7.3} {:>6} {:>6}  {}",
            w.case,
            w.reference,
            format!("{}x{}", w.box_size[0], w.box_size[1]),
            w.gamma,
            w.f_star,
            w.edmd_lambda_over_h,
            format!("{lo:.2}..{hi:.2}"),
            w.shells.map_or("-".to_string(), |c| if c.steady() {
                c.first.to_string()
            } else {
                format!("{}→{}", c.first, c.last)
            }),
            w.model_lambda_over_h,
            100.0 * w.lambda_error,
            w.square.map_or("-".to_string(), |s| {
                let [lo, hi] = s.lambda_over_h_range;
                format!("{:.3} ({lo:.2}..{hi:.2})", s.lambda_over_h)
            }),
            spread(&w.saturated_lambda_over_h),
            w.model_lambda_c_over_h,
            w.law_lambda_over_h,
            period(w.edmd_period.map(u64::from)),
            period(w.model_period),
            verdict
        );
    }
    let c = &r.spectrum;
    let cyc = |p: Option<u64>| p.map_or("none".to_string(), |p| format!("{p} cycles"));
    println!(
        "earlier case-b run (reported): Γ = {}, f* = {}, {} height fields: EDMD λ/h {:.3} \
         ({:.3}..{:.3}), period {}; model {:.3}, period {}; law {:.3}; spectral peak / mean {:.1}, \
         same-phase correlation one cycle apart {:+.2}, two apart {:+.2}",
        c.gamma,
        c.f_star,
        c.samples,
        c.edmd_lambda_over_h,
        c.edmd_lambda_over_h_range[0],
        c.edmd_lambda_over_h_range[1],
        cyc(c.edmd_pattern_period),
        c.shallow_lambda_over_h,
        cyc(c.shallow_pattern_period),
        c.law_lambda_over_h,
        c.edmd_contrast,
        c.edmd_corr[0],
        c.edmd_corr[1]
    );
    println!(
        "criterion: model onset within ±{} of each EDMD leg; the run's stripe count (shell) the same in \
         its window's fields (once per pattern period, where the pattern shows best), λ/h within ±{:.0}% \
         of the layer's, pattern period the layer's; a run whose count moved is reported, not judged, \
         when a steady run at its f* is; the law and the case-b run are not judged",
        shallow::ONSET_TOLERANCE,
        100.0 * shallow::LAMBDA_TOLERANCE
    );
}

fn print_onset(onsets: &[onset::Onset], json: bool) -> Result<()> {
    if json {
        let obj: serde_json::Map<String, serde_json::Value> = onsets
            .iter()
            .map(|o| Ok((o.sweep.name.to_string(), serde_json::to_value(o)?)))
            .collect::<Result<_>>()?;
        println!("{}", serde_json::Value::Object(obj));
        return Ok(());
    }
    let fmt = |f: Option<onset::Fit>| {
        f.map_or("-".to_string(), |f| {
            format!("{:.3} ± {:.3} (χ²/dof {:.1})", f.gamma_c, f.err, f.chi2_dof)
        })
    };
    println!(
        "{:<13} {:>9} {:>6} {:<28} {:<28} {:<16}  verdict",
        "sweep", "published", "points", "Γc up", "Γc down", "hysteresis"
    );
    for o in onsets {
        println!(
            "{:<13} {:>9} {:>6} {:<28} {:<28} {:<16}  {}",
            o.sweep.name,
            o.sweep.published,
            format!("{}+{}", o.up.points.len(), o.down.points.len()),
            fmt(o.up.fit),
            fmt(o.down.fit),
            match (o.hysteresis, o.hysteresis_err) {
                (Some(h), Some(e)) => format!("{h:+.3} ± {e:.3}"),
                _ => "-".to_string(),
            },
            if o.pass {
                "PASS".to_string()
            } else {
                format!("FAIL: {}", o.failures.join("; "))
            }
        );
    }
    for o in onsets {
        for (leg, name) in [(&o.up, "up"), (&o.down, "down")] {
            let pts: Vec<String> = leg
                .points
                .iter()
                .map(|p| format!("{:.1}:{:.2}", p.gamma, p.m))
                .collect();
            if !pts.is_empty() {
                println!("{} {name}, Γ:⟨rms²⟩  {}", o.sweep.name, pts.join(" "));
            }
        }
    }
    println!(
        "criterion: the up leg's Γc within ±{} of the published onset; Γc from the fit \
         ⟨rms²⟩ = a + b·max(0, Γ − Γc) of the top surface's height variance (σ²) at the \
         pattern's phase, its error the larger of the χ² profile's and the jackknife's; \
         hysteresis Γc(up) − Γc(down), reported, not judged",
        onset::TOLERANCE
    );
    Ok(())
}

/// Every validation on its bundled reference, one line each (with `json`, their
/// numbers as one object: `NAME.pass` and the counts and values each line
/// shows, named `NAME.…`, in the order of the lines); fails if any does.
pub fn run_all(json: bool) -> Result<()> {
    let mut r = RunReport::default();
    let mut failed = Vec::new();
    let mut verdict = |r: &mut RunReport, name: &'static str, pass: bool, line: String| {
        r.number(&format!("{name}.pass"), u8::from(pass));
        r.lines.push(format!(
            "{name:<9} {}  {line}",
            if pass { "PASS" } else { "FAIL" }
        ));
        if !pass {
            failed.push(name);
        }
    };
    let rows = ball::compare(None).map_err(|e| anyhow::anyhow!(e))?;
    let pass = rows.iter().filter(|r| r.pass).count();
    let d = ball::doubling_of(None).map_err(|e| anyhow::anyhow!(e))?;
    verdict(
        &mut r,
        "ball",
        pass == rows.len(),
        format!(
            "{pass}/{} rows (orbit, take-off, flight time); the layer doubles at \
             Γ = {:.3} ± {:.3}, the ball at {:.4}",
            rows.len(),
            d.gamma_pd,
            d.gamma_pd_err,
            d.ball_gamma_pd
        ),
    );
    r.number("ball.rows_passed", pass as f64);
    r.number("ball.rows", rows.len() as f64);
    r.number("ball.layer_gamma_pd", d.gamma_pd);
    r.number("ball.layer_gamma_pd_err", d.gamma_pd_err);
    r.number("ball.ball_gamma_pd", d.ball_gamma_pd);

    let panels = figure1::validate(None).map_err(|e| anyhow::anyhow!(e))?;
    let pass = panels.iter().filter(|r| r.pass).count();
    let missing = panels.iter().filter(|r| !r.bundled).count();
    verdict(
        &mut r,
        "figure1",
        pass == panels.len(),
        format!(
            "{pass}/{} panels (kind, period, λ/h){}",
            panels.len(),
            if missing > 0 {
                format!("; {missing} not bundled yet")
            } else {
                String::new()
            }
        ),
    );
    r.number("figure1.panels_passed", pass as f64);
    r.number("figure1.panels", panels.len() as f64);
    r.number("figure1.not_bundled", missing as f64);

    let onsets = onset::validate(None).map_err(|e| anyhow::anyhow!(e))?;
    let line: Vec<String> = onsets
        .iter()
        .map(|o| match (o.gamma_c, o.err) {
            (Some(g), Some(e)) => format!("{} Γc = {g:.3} ± {e:.3}", o.sweep.name),
            _ => format!("{} not bundled", o.sweep.name),
        })
        .collect();
    verdict(
        &mut r,
        "onset",
        onsets.iter().all(|o| o.pass),
        line.join("; "),
    );
    for o in &onsets {
        let name = format!("onset.{}", o.sweep.name);
        r.number(&format!("{name}.gamma_c"), o.gamma_c.unwrap_or(f64::NAN));
        r.number(&format!("{name}.gamma_c_err"), o.err.unwrap_or(f64::NAN));
    }

    let sr = shallow::validate(None, false).map_err(|e| anyhow::anyhow!(e))?;
    let onsets_ok = sr.onsets.iter().filter(|o| o.pass).count();
    let waves_ok = sr
        .wavelengths
        .iter()
        .filter(|w| w.verdict() == Some(true))
        .count();
    let judged = sr
        .wavelengths
        .iter()
        .filter(|w| w.verdict().is_some())
        .count();
    verdict(
        &mut r,
        "shallow",
        sr.pass,
        format!(
            "{onsets_ok}/{} onsets within ±{} of EDMD; {waves_ok}/{judged} judged EDMD runs \
             (Figure 1, strips) stationary, with λ/h within {:.0}% and the period right{}",
            sr.onsets.len(),
            shallow::ONSET_TOLERANCE,
            100.0 * shallow::LAMBDA_TOLERANCE,
            match sr.wavelengths.len() - judged {
                0 => String::new(),
                n => format!(" ({n} unsettled, reported)"),
            }
        ),
    );
    r.number("shallow.onsets_passed", onsets_ok as f64);
    r.number("shallow.onsets", sr.onsets.len() as f64);
    r.number("shallow.runs_passed", waves_ok as f64);
    r.number("shallow.runs", judged as f64);

    match lattice::validate(None) {
        Ok((cases, refused)) => {
            let line: Vec<String> = cases
                .iter()
                .map(|c| {
                    let fits = |ok: bool| if ok { "fit" } else { "misfit" };
                    let law = match (c.crystal.is_some(), c.bath) {
                        (true, Some(bath)) => format!(
                            "springs {}, oscillators {}, model {}",
                            fits(c.dispersion),
                            fits(bath),
                            if c.predicted == Some(true) {
                                "predicts"
                            } else {
                                "misses"
                            }
                        ),
                        _ if c.dispersion => "[11] branch fitted".to_string(),
                        _ => "[11] branch not resolved".to_string(),
                    };
                    format!(
                        "μ = {}{}: {} sites, ψ4 {:.2}, {law}, Lindemann {:.4}",
                        c.mu,
                        box_label(c.series, c.box_side),
                        c.sites,
                        c.psi4,
                        c.lindemann_edmd
                    )
                })
                .chain(refused.iter().map(|r| {
                    format!(
                        "μ = {}{}: not a lattice",
                        r.mu,
                        box_label(r.series, r.box_side)
                    )
                }))
                .collect();
            let (model_mu, _) = lattice::model_melting();
            let edmd_mu = lattice::melting_mu(&cases, &refused);
            let melting = format!(
                "melting at μ = {} (EDMD), {} (model)",
                edmd_mu.map_or("-".into(), |m| format!("{m:.3}")),
                model_mu.map_or("never".into(), |m| format!("{m:.3}"))
            );
            let size = lattice::largest_crystal(&cases).map_or(0, |c| c.sites);
            let pass = cases.iter().all(|c| c.pass)
                && size >= lattice::CRYSTAL_SITES_MIN
                && lattice::melting_agrees(model_mu, edmd_mu);
            verdict(
                &mut r,
                "lattice",
                pass,
                format!(
                    "{}; largest crystal {size} sites (≥ {}); {melting}",
                    line.join("; "),
                    lattice::CRYSTAL_SITES_MIN
                ),
            );
            for c in &cases {
                let name = match (c.series, c.box_side) {
                    (false, Some(l)) => format!("lattice.mu={}.box{l}", c.mu),
                    _ => format!("lattice.mu={}", c.mu),
                };
                r.number(&format!("{name}.psi4"), c.psi4);
                r.number(&format!("{name}.dispersion"), u8::from(c.dispersion));
                r.number(&format!("{name}.lindemann"), c.lindemann_edmd);
            }
            r.number("lattice.refused", refused.len() as f64);
        }
        Err(e) => verdict(&mut r, "lattice", false, e.to_string()),
    }

    let (gc, k_pattern) = sh::onset_reference(None);
    match sh::validate(None, gc, k_pattern) {
        Ok(v) => {
            let failed_checks: Vec<&str> = v
                .checks
                .iter()
                .filter(|c| c.verdict != "PASS")
                .map(|c| c.name)
                .collect();
            verdict(
                &mut r,
                "sh",
                v.pass,
                format!(
                    "{} Γ bundled; Γc extrapolated {}; {}",
                    v.levels.len(),
                    v.gamma_c_extrapolated
                        .map_or("none".to_string(), |g| format!("{g:.3}")),
                    if failed_checks.is_empty() {
                        "every criterion met".to_string()
                    } else {
                        format!("not met: {}", failed_checks.join(", "))
                    }
                ),
            );
            r.number("sh.levels", v.levels.len() as f64);
            r.number(
                "sh.gamma_c_extrapolated",
                v.gamma_c_extrapolated.unwrap_or(f64::NAN),
            );
            r.number("sh.criteria_not_met", failed_checks.len() as f64);
        }
        Err(e) => verdict(&mut r, "sh", false, e.to_string()),
    }
    super::print_report_as(&r, json)?;
    if !failed.is_empty() {
        anyhow::bail!("validation failed: {}", failed.join(", "));
    }
    Ok(())
}
