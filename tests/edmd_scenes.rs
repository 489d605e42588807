//! EDMD scenes: the shipped scene files load, bad values are clear errors, and a
//! run of 2M cycles equals M cycles plus a resume of M, byte for byte.

use shaken::edmd::scene::EdmdScene;
use shaken::edmd::state::STATE_FILE;
use shaken::scene::SceneFile;
use std::path::Path;

const SMALL: &str = r#"
model = "edmd"
[drive]
gamma = 3.0
f_star = 0.4
[layer]
box = [5.0, 5.0]
depth = 3.0
sides = "periodic"
[effects]
friction = { mu = 0.5, beta0 = 0.35 }
restitution = { e0 = 0.7, law = "bizon" }
contact_time = { tc = 1e-4 }
[run]
cycles = 4
seed = 9
[observe]
flight = { bins = 100 }
"#;

fn scene(text: &str) -> Result<EdmdScene, shaken::scene::SceneError> {
    let f = SceneFile::from_text(Path::new("test.toml"), text.to_string())?;
    EdmdScene::from_file(&f)
}

#[test]
fn shipped_scenes_load() {
    for name in [
        "cooling",
        "ball-check",
        "bizon-a",
        "bizon-b",
        "bizon-cd",
        "bizon-e",
        "bizon-f",
        "bizon-g",
        "bizon-h",
        "rest",
    ] {
        let path = format!("{}/models/edmd-{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let f = SceneFile::read(Path::new(&path)).expect("read");
        shaken::registry::build(&f).unwrap_or_else(|e| panic!("{path}: {e}"));
    }
    let b = scene(
        &std::fs::read_to_string(format!(
            "{}/models/edmd-bizon-b.toml",
            env!("CARGO_MANIFEST_DIR")
        ))
        .expect("read"),
    )
    .expect("scene");
    assert_eq!(b.particles, 60_000);
    assert!((b.depth - 5.42).abs() < 0.005);
}

#[test]
fn bad_values_name_key_value_and_range() {
    let cases = [
        ("mu = 0.5", "mu = -1.0", "effects.friction.mu"),
        (
            "e0 = 0.7, law = \"bizon\"",
            "e0 = 0.7, law = \"constant\"",
            "effects.restitution.law",
        ),
        ("box = [5.0, 5.0]", "box = [1.0, 5.0]", "layer.box[0]"),
        ("tc = 1e-4", "tc = 1.0", "effects.contact_time.tc"),
        ("bins = 100", "bins = 1", "observe.flight.bins"),
    ];
    for (from, to, key) in cases {
        let text = SMALL.replace(from, to);
        let err = scene(&text).expect_err(to).to_string();
        assert!(err.contains(key), "{to}: {err}");
    }
    let err = scene(&SMALL.replace("[run]", "[effects.noise]\nx = 1\n[run]")).expect_err("unknown");
    assert!(err.to_string().contains("noise"), "{err}");
}

#[test]
fn resumed_run_equals_uninterrupted_run_byte_for_byte() {
    let sc = scene(SMALL).expect("scene");
    let base = std::env::temp_dir().join(format!("shaken-edmd-resume-{}", std::process::id()));
    let (full, half) = (base.join("full"), base.join("half"));
    sc.run_cycles(4, &full, None, true).expect("full run");
    sc.run_cycles(2, &half, None, true).expect("first half");
    sc.run_cycles(2, &half, Some(&half), true).expect("resume");
    let a = std::fs::read(full.join(STATE_FILE)).expect("state");
    let b = std::fs::read(half.join(STATE_FILE)).expect("state");
    assert_eq!(a.len(), b.len());
    assert!(a == b, "resumed state differs");
    // The flights of the two halves are the flights of the whole run (a flight
    // open at the break is carried in the state and closed by the resume).
    let rows = |p: &Path| -> Vec<String> {
        std::fs::read_to_string(p)
            .expect("csv")
            .lines()
            .filter(|l| !l.starts_with('#') && !l.starts_with("takeoff_cycle"))
            .map(String::from)
            .collect()
    };
    let whole = rows(&full.join("flight.csv"));
    let mut parts = rows(&half.join("flight.csv"));
    parts.extend(rows(&half.join("flight-from-000002.csv")));
    assert_eq!(whole, parts);
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn bundled_reference_compares_with_the_ball() {
    // The bundled reference loads for every Γ and each of the ball's flights per
    // period is compared with a group of at least 15 layer flights.
    // - The layer follows the ball's kind of orbit at every Γ: its flights per
    //   cycle equal the ball's within 0.05 (measured: 1 at Γ ≤ 4.5, where the
    //   ball's period-2 orbit at Γ = 4 and 4.5 has two flights; 1/2 at Γ = 5 and 6,
    //   one flight every two cycles).
    // - Flights longer than a cycle are measured whole: where the ball flies
    //   more than 1.2 cycles the layer flies more than one cycle too (measured
    //   1.20 vs 1.27 at Γ = 4.5, 1.63 vs 1.73 at 5, 1.68 vs 1.94 at 6).
    // - At Γ = 2, where the layer stays compact, its flight time agrees with the
    //   ball's within 0.05 cycles and its take-off phase within 0.02 cycles
    //   (measured: 0.728 vs 0.741, 0.084 vs 0.083). Elsewhere the layer flies
    //   0.07–0.26 cycles less than the ball and the table says so.
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/reference/edmd-ball");
    let rows = shaken::validate::ball::compare(Some(&root)).expect("compare");
    // The copy compiled into the binary is the same reference.
    let bundled = shaken::validate::ball::compare(None).expect("compare bundled");
    assert_eq!(
        serde_json::to_string(&rows).unwrap(),
        serde_json::to_string(&bundled).unwrap()
    );
    for &g in &shaken::validate::ball::GAMMAS {
        assert!(rows.iter().any(|r| r.gamma == g), "Γ = {g} missing");
    }
    for r in &rows {
        assert!(r.flights >= 15, "{r:?}");
        assert!(r.layer_flight.is_finite() && r.ball_flight.is_finite());
        assert!(
            (r.layer_flights_per_cycle - r.ball_flights_per_cycle).abs() < 0.05,
            "{r:?}"
        );
        if r.ball_flight > 1.2 {
            assert!(r.layer_flight > 1.0, "{r:?}");
        }
    }
    let g2 = &rows[0];
    assert_eq!((g2.gamma, g2.ranks), (2.0, 1));
    assert!((g2.layer_flight - g2.ball_flight).abs() < 0.05, "{g2:?}");
    assert!((g2.layer_takeoff - g2.ball_takeoff).abs() < 0.02, "{g2:?}");
}

#[test]
fn a_flight_open_at_a_resume_is_completed_by_the_resumed_run() {
    // At Γ = 5 this layer flies from cycle 1.11 to 2.13 (measured): the flight is
    // open when the first half ends at cycle 2, and the resume must report it whole.
    let sc = scene(&SMALL.replace("gamma = 3.0", "gamma = 5.0")).expect("scene");
    let base = std::env::temp_dir().join(format!("shaken-edmd-open-{}", std::process::id()));
    let (full, half) = (base.join("full"), base.join("half"));
    sc.run_cycles(3, &full, None, true).expect("full run");
    sc.run_cycles(2, &half, None, true).expect("first half");
    sc.run_cycles(1, &half, Some(&half), true).expect("resume");
    let table = |p: &Path| shaken::output::Table::read(p).expect("flight table");
    let whole = table(&full.join("flight.csv"));
    let first = table(&half.join("flight.csv"));
    let second = table(&half.join("flight-from-000002.csv"));
    let mut parts = first.rows.clone();
    parts.extend(second.rows.iter().cloned());
    assert_eq!(whole.rows, parts);
    let (c0, c1) = (
        whole.column("takeoff_cycle").expect("column"),
        whole.column("landing_cycle").expect("column"),
    );
    assert!(
        second.rows.iter().any(|r| r[c0] < 2.0 && r[c1] >= 2.0),
        "no flight spans the resume: {:?}",
        whole.rows
    );
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn pattern_reads_a_run_and_refuses_a_truncated_field() {
    // A 5σ box for 4 cycles recording the height field twice a cycle: the
    // command writes the spectrum and its figure and reports a wavelength that
    // fits in the box; a truncated height_field.npz is an error naming the file.
    let dir = std::env::temp_dir().join(format!("shaken-pattern-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let text = SMALL.replace(
        "flight = { bins = 100 }",
        "height_field = { phases = [0.0, 0.5], cell = 1.0 }",
    );
    scene(&text)
        .expect("scene")
        .run_cycles(4, &dir, None, true)
        .expect("run");
    assert!(dir.join("height_field-phase0.50.png").exists());
    let bin = env!("CARGO_BIN_EXE_shaken");
    let out = std::process::Command::new(bin)
        .args(["-q", "edmd", "pattern", "--json", "--from-cycle", "1"])
        .arg(&dir)
        .output()
        .expect("shaken");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(v["samples"], 6);
    let lambda = v["lambda"].as_f64().expect("lambda");
    assert!(
        lambda > 1.0 && lambda <= 5.0 * 2.0f64.sqrt() + 1e-9,
        "λ = {lambda}"
    );
    let csv = std::fs::read_to_string(dir.join("height_spectrum.csv")).expect("csv");
    shaken::edmd::pattern::HeightSpectrum::parse(&csv, "csv").expect("spectrum reads back");
    assert!(dir.join("height_spectrum.png").exists());
    let npz = dir.join("height_field.npz");
    let bytes = std::fs::read(&npz).expect("npz");
    // The command's error, which it must fail with.
    let refusal = || {
        let out = std::process::Command::new(bin)
            .args(["-q", "edmd", "pattern"])
            .arg(&dir)
            .output()
            .expect("shaken");
        assert!(!out.status.success());
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    std::fs::write(&npz, &bytes[..bytes.len() / 2]).expect("truncate");
    let err = refusal();
    assert!(err.contains("height_field.npz"), "{err}");
    assert!(err.contains("truncated"), "{err}");
    // A run that recorded no height field: the error says what the scene lacks.
    std::fs::remove_file(&npz).expect("remove");
    let err = refusal();
    assert!(err.contains("recorded no height fields"), "{err}");
    std::fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn full_size_layer_makes_an_f_over_2_pattern_at_the_law_wavelength() {
    // The bundled Bizon case-b reference: the layer's pattern repeats every two
    // cycles (band-limited correlation one cycle apart below -0.9, two apart above
    // 0.9), as the shallow model predicts; the measured dispersion law lies
    // inside the box's resolution of the layer's wavelength (half a shell
    // 2π/100σ either side of k*). The shallow model's wavelength, calibrated on
    // the onsets, is judged (and fails) in `shaken validate shallow`.
    let c = shaken::validate::shallow::compare(None).expect("bundled reference");
    assert_eq!((c.gamma, c.f_star, c.samples), (3.0, 0.44, 60));
    assert!(
        c.edmd_corr[0] < -0.9 && c.edmd_corr[1] > 0.9,
        "{:?}",
        c.edmd_corr
    );
    assert_eq!(c.edmd_pattern_period, Some(2));
    assert_eq!(c.shallow_pattern_period, Some(2));
    assert!(c.edmd_contrast > 10.0, "contrast {}", c.edmd_contrast);
    let [lo, hi] = c.edmd_lambda_over_h_range;
    let law = c.law_lambda_over_h;
    assert!(lo < law && law < hi, "law λ/h = {law} outside {lo}..{hi}");
    // The copy in models/ is the one compiled in.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/reference/edmd-bizon-b");
    let d = shaken::validate::shallow::compare(Some(&dir)).expect("reference directory");
    assert_eq!(d.edmd_lambda_over_h, c.edmd_lambda_over_h);
}

#[test]
fn the_rest_floor_is_an_effect_checked_like_the_others() {
    use shaken::scene::Job;
    let with = |v: &str| {
        SMALL.replace(
            "contact_time = { tc = 1e-4 }",
            &format!("contact_time = {{ tc = 1e-4 }}\nrest = {{ elastic_below = {v} }}"),
        )
    };
    let s = scene(&with("0.05")).expect("scene");
    assert_eq!(s.config.elastic_below, 0.05);
    assert!(
        s.summary()
            .contains("rest: impacts slower than 0.05 √(gσ) elastic")
    );
    // Absent, it is off and said to be.
    let off = scene(SMALL).expect("scene");
    assert_eq!(off.config.elastic_below, 0.0);
    assert!(off.summary().contains("rest off"));
    for bad in ["0", "-0.1", "2"] {
        let e = scene(&with(bad)).expect_err(bad).to_string();
        assert!(
            e.contains("effects.rest.elastic_below") && e.contains("0 < elastic_below ≤ 1"),
            "{e}"
        );
    }
}

#[test]
fn the_rest_floor_changes_nothing_when_fast_and_elasticises_slow_impacts() {
    // A flying layer at Γ = 3 with a floor far below its impact speeds makes the
    // same collisions as without it; with a floor of 1 √(gσ) no impact slower
    // than that dissipates, and fewer do.
    use shaken::edmd::{EventKind, Omega};
    let count = |text: &str| {
        let s = scene(text).expect("scene");
        let mut e = s.engine::<Omega>().expect("engine");
        let (mut dissipative, mut all, mut slowest) = (0u64, 0u64, f64::INFINITY);
        e.run_until(2.0 * s.period, |_, ev| {
            if let (EventKind::Pair | EventKind::Plate, Some(o)) = (ev.kind, ev.outcome) {
                all += 1;
                if o.e < 1.0 || o.beta > -1.0 {
                    dissipative += 1;
                    slowest = slowest.min(o.vn.abs());
                }
            }
        });
        (all, dissipative, e.stats().collisions(), slowest)
    };
    let rest = |v: &str| {
        SMALL.replace(
            "contact_time = { tc = 1e-4 }",
            &format!("contact_time = {{ tc = 1e-4 }}\nrest = {{ elastic_below = {v} }}"),
        )
    };
    let base = count(SMALL);
    assert!(base.1 > 0, "{base:?}");
    let tiny = count(&rest("1e-9"));
    assert_eq!(tiny, base, "a floor below every impact changes nothing");
    let high = count(&rest("1"));
    assert!(high.3 >= 1.0, "{high:?}");
    let (frac, frac0) = (high.1 as f64 / high.0 as f64, base.1 as f64 / base.0 as f64);
    assert!(frac < frac0, "{high:?} against {base:?}");
}

#[test]
fn impact_speeds_are_observed_without_changing_the_run_and_add_up_across_a_resume() {
    // The layer of SMALL with impact histograms in windows of 2 cycles and
    // log-spaced ones: the same state, byte for byte, as without them; a run of
    // 4 cycles broken after 3 (inside a window) writes windows whose counts add
    // up to the unbroken run's; the counts per window are the collisions the
    // run reports; and the histograms hold every pair and plate collision.
    let with = |w: &str| {
        SMALL.replace(
            "[observe]\n",
            &format!("[observe]\nimpacts = {{ bins = 20, max = 2.0, {w} }}\n"),
        )
    };
    let base = std::env::temp_dir().join(format!("shaken-edmd-impacts-{}", std::process::id()));
    let (plain, full, half, log) = (
        base.join("plain"),
        base.join("full"),
        base.join("half"),
        base.join("log"),
    );
    scene(SMALL)
        .expect("scene")
        .run_cycles(4, &plain, None, true)
        .expect("plain run");
    let sc = scene(&with("every = 2")).expect("scene");
    let report = sc.run_cycles(4, &full, None, true).expect("observed run");
    sc.run_cycles(3, &half, None, true).expect("first part");
    sc.run_cycles(1, &half, Some(&half), true).expect("resume");
    scene(&with("per_decade = 2"))
        .expect("scene")
        .run_cycles(4, &log, None, true)
        .expect("log run");
    let state = |d: &Path| std::fs::read(d.join(STATE_FILE)).expect("state");
    for d in [&full, &half, &log] {
        assert!(
            state(d) == state(&plain),
            "{}: the observed run differs",
            d.display()
        );
    }
    let read = |p: &Path| {
        shaken::output::Table::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
    };
    let col = |t: &shaken::output::Table, name: &str| -> Vec<f64> {
        let k = t.column(name).expect(name);
        t.rows.iter().map(|r| r[k]).collect()
    };
    let means = read(&full.join("impact_means.csv"));
    assert_eq!(col(&means, "cycle_from"), [0.0, 2.0]);
    assert_eq!(col(&means, "cycle_to"), [2.0, 4.0]);
    let counted: f64 = col(&means, "pair")
        .iter()
        .chain(&col(&means, "plate"))
        .sum();
    let reported = report
        .numbers
        .iter()
        .find(|(k, _)| k == "collisions")
        .expect("collisions")
        .1;
    assert_eq!(
        counted, reported,
        "every collision is in a histogram (no walls or lid here)"
    );
    let hist = read(&full.join("impacts.csv"));
    assert_eq!(hist.rows.len(), 2 * 21);
    let binned: f64 = col(&hist, "pair").iter().chain(&col(&hist, "plate")).sum();
    assert_eq!(binned, counted);
    assert!(col(&means, "pair_dissipative").iter().all(|&d| d > 0.0));
    // The broken run: windows [0, 2), [2, 3) and, resumed, [3, 4).
    let first = read(&half.join("impact_means.csv"));
    let second = read(&half.join("impact_means-from-000003.csv"));
    assert_eq!(col(&first, "cycle_to"), [2.0, 3.0]);
    assert_eq!(col(&second, "cycle_from"), [3.0]);
    for name in ["pair", "plate", "pair_dissipative", "plate_dissipative"] {
        let (a, b, c) = (col(&means, name), col(&first, name), col(&second, name));
        assert_eq!(a[0], b[0], "{name}");
        assert_eq!(a[1], b[1] + c[0], "{name}");
    }
    // Log-spaced windows end at cycles 1 and 3 (round(10^(1/2)) = 3), then 4.
    let logged = read(&log.join("impact_means.csv"));
    assert_eq!(col(&logged, "cycle_to"), [1.0, 3.0, 4.0]);
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn impact_speed_options_are_checked() {
    let with = |o: &str| SMALL.replace("[observe]\n", &format!("[observe]\nimpacts = {{ {o} }}\n"));
    for (o, key) in [
        ("bins = 1, max = 1.0, every = 1", "observe.impacts.bins"),
        ("bins = 10, max = 0.0, every = 1", "observe.impacts.max"),
        ("bins = 10, max = 1.0, every = 0", "observe.impacts.every"),
        (
            "bins = 10, max = 1.0, per_decade = 0",
            "observe.impacts.per_decade",
        ),
        ("bins = 10, max = 1.0", "observe.impacts.every"),
        (
            "bins = 10, max = 1.0, every = 1, per_decade = 3",
            "observe.impacts.per_decade",
        ),
    ] {
        let err = scene(&with(o)).expect_err(o).to_string();
        assert!(err.contains(key), "{o}: {err}");
    }
    assert!(scene(&with("bins = 10, max = 1.0, per_decade = 3")).is_ok());
}

#[test]
fn a_run_started_from_another_records_where_from_and_its_bundle_says_so() {
    // Run A for 4 cycles; run B from A's end under Γ = 2.9: B's run.json and
    // its bundle's provenance name A and the cycle (4), A's name no start.
    let base = std::env::temp_dir().join(format!("shaken-initial-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).expect("dir");
    let file = base.join("small.toml");
    let text = SMALL.replace(
        "flight = { bins = 100 }",
        "height_field = { phases = [0.0, 0.5], cell = 1.0 }",
    );
    std::fs::write(&file, text).expect("scene");
    let (a, b, bundle) = (base.join("a"), base.join("b"), base.join("bundle"));
    let bin = env!("CARGO_BIN_EXE_shaken");
    let shaken = |args: &[&std::ffi::OsStr]| {
        let out = std::process::Command::new(bin)
            .arg("-q")
            .args(args)
            .output()
            .expect("shaken");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    let os = |s: &str| std::ffi::OsString::from(s);
    shaken(&[
        &os("edmd"),
        &os("run"),
        file.as_os_str(),
        &os("--out"),
        a.as_os_str(),
    ]);
    shaken(&[
        &os("edmd"),
        &os("run"),
        file.as_os_str(),
        &os("--set"),
        &os("drive.gamma=2.9"),
        &os("--out"),
        b.as_os_str(),
        &os("--initial"),
        a.as_os_str(),
    ]);
    let json = |p: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).expect("read")).expect("json")
    };
    assert!(json(&a.join("run.json")).get("initial").is_none());
    let initial = &json(&b.join("run.json"))["initial"];
    assert_eq!(initial["run"], a.display().to_string());
    assert_eq!(initial["cycle"], 4);
    shaken(&[
        &os("edmd"),
        &os("bundle"),
        b.as_os_str(),
        &os("--to"),
        bundle.as_os_str(),
        &os("--tables-only"),
    ]);
    let prov = json(&bundle.join("provenance.json"));
    assert_eq!(&prov["initial"], initial);
    let command = prov["command"].as_str().expect("command");
    assert!(
        command.contains(&format!("--initial {}", a.display())),
        "{command}"
    );
    let _ = std::fs::remove_dir_all(&base);
}
