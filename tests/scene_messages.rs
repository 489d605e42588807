//! Scene errors speak the scene's language, not Rust's: a value of the wrong
//! type says what the key expects (a number, a whole number, a table like the
//! one it should be), never a Rust type or schema struct name.

mod common;

use common::scene;

fn error_of(text: &str) -> String {
    match scene(text) {
        Ok(_) => panic!("scene accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// No Rust type names.
fn plain(msg: &str) {
    for rust in [
        "f64",
        "usize",
        "u64",
        "struct ",
        "Spec",
        "floating point",
        "Some(",
    ] {
        assert!(!msg.contains(rust), "`{rust}` in: {msg}");
    }
}

#[test]
fn wrong_types_say_what_the_key_expects() {
    let ball =
        "model = \"ball\"\njob = \"orbit\"\n[drive]\ngamma = 3.0\n[effects]\nrestitution = 0.5\n";
    let msg = error_of(ball);
    plain(&msg);
    assert!(
        msg.contains("the number 0.5") && msg.contains("expected a table like { e = 0.5 }"),
        "{msg}"
    );

    let msg = error_of("model = \"ball\"\njob = \"orbit\"\n[drive]\ngamma = \"3\"\n");
    plain(&msg);
    assert!(msg.contains("expected a number"), "{msg}");

    let edmd = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/edmd-ball-check.toml"),
    )
    .unwrap();
    let msg = error_of(&edmd.replace(
        "restitution = { e0 = 0.7, law = \"bizon\" }",
        "restitution = 0.7",
    ));
    plain(&msg);
    assert!(msg.contains("expected a table"), "{msg}");

    let lattice = "model = \"lattice\"\n[lattice]\nn = 2.5\na = 1.0\nm = 1.0\nk1 = 1.0\n[run]\ndt = 0.1\nduration = 10.0\ninitial_temperature = 0.0\n";
    let msg = error_of(lattice);
    plain(&msg);
    assert!(msg.contains("expected a whole number"), "{msg}");
    let msg = error_of(
        &lattice
            .replace("n = 2.5", "n = 4")
            .replace("[run]", "[effects]\nk2 = 0.5\n[run]"),
    );
    plain(&msg);
    assert!(msg.contains("expected a table like { k2 = 0.5 }"), "{msg}");

    let sh = "model = \"swift-hohenberg\"\n[params]\nepsilon = -0.1\n[effects]\nnoise = 0.01\n[domain]\nn = 32\nperiods = 4\n[run]\ntime = 50.0\ndt = 0.5\n";
    let msg = error_of(sh);
    plain(&msg);
    assert!(
        msg.contains("expected a table like { strength = 0.01 }"),
        "{msg}"
    );
}
