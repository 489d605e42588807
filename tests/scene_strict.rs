//! Strict scenes: a key the job does not read, an output nothing observes and
//! a lattice too small for what it observes are refused at check time, and
//! `scene check` names every effect with its values.

mod common;

use shaken::lattice::fit::{fit_tracks, parse_tracks};
use shaken::scene::RunContext;

fn refused(text: &str) -> String {
    match common::scene(text) {
        Ok(_) => panic!("scene accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

fn model(name: &str) -> String {
    std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("models/{name}")),
    )
    .expect("shipped scene")
}

#[test]
fn a_key_the_job_does_not_read_is_refused() {
    let orbit = "model = \"ball\"\njob = \"orbit\"\n[drive]\ngamma = 3.0\n";
    assert!(common::scene(orbit).is_ok());
    let msg = refused(&orbit.replace("gamma = 3.0", "gamma = 3.0\ngamma_min = 2.0"));
    assert!(
        msg.contains("job = \"orbit\" does not use `drive.gamma_min`") && msg.contains("remove it"),
        "{msg}"
    );
    let transitions = "model = \"ball\"\njob = \"transitions\"\n[drive]\ngamma_min = 2.0\ngamma_max = 4.0\n[run]\ntransient = 10\n[output]\npng = \"t.png\"\n";
    let msg = refused(transitions);
    assert!(
        msg.contains("`run.transient`, `output.png`") && msg.contains("remove them"),
        "{msg}"
    );
    let map = model("ball-map.toml");
    assert!(refused(&map.replace("[drive]", "[drive]\ngamma = 3.0")).contains("`drive.gamma`"));

    let neutral = model("shallow-neutral.toml");
    assert!(common::scene(&neutral).is_ok());
    let msg = refused(&format!("{neutral}\n[layer]\nbox = [10.0, 10.0]\n"));
    assert!(
        msg.contains("job = \"neutral\" does not use `layer.box`"),
        "{msg}"
    );

    let melt = model("lattice-melt.toml");
    assert!(common::scene(&melt).is_ok());
    let msg = refused(&format!("{melt}\n[observe]\ntracks = true\n"));
    assert!(
        msg.contains("job = \"melt\"") && msg.contains("`observe`"),
        "{msg}"
    );
    let seed = model("lattice-seed.toml");
    let msg = refused(&seed.replace("[output]", "[output]\ncsv = \"x.csv\""));
    assert!(msg.contains("`output.csv`"), "{msg}");
}

#[test]
fn an_output_nothing_observes_is_refused() {
    let seed = model("lattice-seed.toml");
    assert!(common::scene(&seed).is_ok());
    let msg = refused(&seed.replace("tracks = true", "tracks = false"));
    assert!(
        msg.contains("`output.peaks` needs `observe.tracks = true`"),
        "{msg}"
    );
    let msg = refused(&seed.replace("dispersion = true", "dispersion = false"));
    assert!(
        msg.contains("`output.dispersion` needs `observe.dispersion = true`"),
        "{msg}"
    );
}

/// A small Langevin lattice of side `n` recording what `observe` says.
fn lattice(n: usize, observe: &str, output: &str) -> String {
    format!(
        "model = \"lattice\"\n[lattice]\nn = {n}\na = 1.0\nm = 1.0\nk1 = 1.0\n[effects]\nk2 = {{ k2 = 0.5 }}\nlangevin = {{ gamma = 0.02, temperature = 1e-3 }}\n[run]\ndt = 0.05\nduration = 200.0\nsample_every = 20\nseed = 3\n[observe]\n{observe}\n[output]\n{output}\n"
    )
}

#[test]
fn a_lattice_too_small_for_what_it_observes_is_refused() {
    let dispersion = "dispersion = true";
    let msg = refused(&lattice(3, dispersion, "dispersion = \"d.csv\""));
    assert!(
        msg.contains("`observe.dispersion` needs `lattice.n` >= 4") && msg.contains("n = 3"),
        "{msg}"
    );
    assert!(common::scene(&lattice(4, dispersion, "dispersion = \"d.csv\"")).is_ok());

    let tracks = "tracks = true";
    let msg = refused(&lattice(6, tracks, "peaks = \"p.csv\""));
    assert!(
        msg.contains("`observe.tracks` needs `lattice.n` >= 7"),
        "{msg}"
    );
    assert!(common::scene(&lattice(7, tracks, "peaks = \"p.csv\"")).is_ok());
    // The bound is the fit's: of the tracks of an 8 × 8 run (sites numbered
    // y·8 + x), a 7 × 7 block fits and a 6 × 6 block is not square to it.
    let out = common::scratch("scene-strict-tracks");
    common::scene(&lattice(8, tracks, "peaks = \"p.csv\""))
        .expect("scene")
        .run(&RunContext {
            out_dir: out.clone(),
            quiet: true,
        })
        .expect("run");
    let rows =
        parse_tracks(&std::fs::read_to_string(out.join("p.csv")).expect("tracks")).expect("parse");
    std::fs::remove_dir_all(&out).expect("clean up");
    let block = |side: u64| {
        let kept: Vec<_> = rows
            .iter()
            .filter(|r| r.id % 8 < side && r.id / 8 < side)
            .cloned()
            .collect();
        fit_tracks(&kept)
    };
    assert!(block(7).is_ok());
    let err = block(6).expect_err("a 6 × 6 patch is not square to the fit");
    assert!(err.to_string().contains("median neighbours"), "{err}");
}

#[test]
fn scene_check_names_every_effect_with_its_values() {
    let d = common::scratch("scene-strict-check");
    let check = |text: &str| {
        let path = d.join("s.toml");
        std::fs::write(&path, text).unwrap();
        let o = common::shaken(&["scene", "check", path.to_str().unwrap()], &d);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).to_string()
    };
    let b = model("edmd-bizon-b.toml");
    let full = check(&b);
    for want in [
        "Γ = 3, f* = 0.44",
        "friction μ = 0.5, β0 = 0.35",
        "restitution Bizon law e0 = 0.7",
        "polydispersity ±1%",
        "contact_time t_c = 0.0001",
        "periodic sides",
    ] {
        assert!(full.contains(want), "`{want}` in {full}");
    }
    let elastic = check(&b.replace("restitution = { e0 = 0.7, law = \"bizon\" }\n", ""));
    assert!(
        elastic.contains("restitution off (elastic grains)"),
        "{elastic}"
    );
    let no_tc = check(&b.replace("contact_time = { tc = 1e-4 }\n", ""));
    assert!(no_tc.contains("contact_time off"), "{no_tc}");
    let smooth = check(&b.replace("friction = { mu = 0.5, beta0 = 0.35 }\n", ""));
    assert!(smooth.contains("friction off"), "{smooth}");
    assert!(full != elastic && full != no_tc && full != smooth);

    let lattice = check(&model("lattice-modulated.toml"));
    assert!(lattice.contains("modulation amplitude"), "{lattice}");
    let shallow = check(&model("shallow-pattern.toml"));
    assert!(shallow.contains("friction"), "{shallow}");
    std::fs::remove_dir_all(&d).unwrap();
}
