//! One test over the model registry: what holds for every model holds for
//! each one the registry lists, including a model added later.

mod common;

use shaken::registry::{self, MODELS};
use shaken::scene::{SceneError, SceneFile};
use std::path::Path;

#[test]
fn every_shipped_scene_loads_names_a_registered_model_and_builds() {
    let mut count = 0;
    for entry in std::fs::read_dir("models").unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let file = SceneFile::read(&path).unwrap_or_else(|e| panic!("{e}"));
        registry::entry(&file).unwrap_or_else(|e| panic!("{e}"));
        let job = registry::build(&file).unwrap_or_else(|e| panic!("{e}"));
        assert!(!job.summary().is_empty(), "{}", path.display());
        count += 1;
    }
    assert!(count >= 5, "{count} scenes");
}

#[test]
fn every_model_carries_a_scene_to_start_from_that_builds() {
    // A user starts from `shaken scene example MODEL`; a model's folder
    // carries it (ModelEntry::example), so a new model is checked here too.
    for m in MODELS {
        let path = format!("{} example", m.name);
        let file = SceneFile::from_text(Path::new(&path), m.example.to_string())
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(registry::entry(&file).unwrap().name, m.name, "{path}");
        let job = registry::build(&file).unwrap_or_else(|e| panic!("{e}"));
        assert!(!job.summary().is_empty(), "{path}");
    }
}

#[test]
fn scene_example_prints_each_models_scene_and_names_the_models_otherwise() {
    let d = common::scratch("registry-example");
    for m in MODELS {
        let o = common::shaken(&["scene", "example", m.name], &d);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(String::from_utf8_lossy(&o.stdout), m.example, "{}", m.name);
    }
    let o = common::shaken(&["scene", "example", "wobble"], &d);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    for m in MODELS {
        assert!(err.contains(m.name), "{err}");
    }
}

#[test]
fn every_model_refuses_an_effect_of_another_and_names_its_owners() {
    for m in MODELS {
        for other in MODELS.iter().filter(|o| o.name != m.name) {
            for &effect in other.effects.iter().filter(|e| !m.effects.contains(e)) {
                let text = format!("model = \"{}\"\n[effects]\n{effect} = {{}}\n", m.name);
                let file = SceneFile::from_text(Path::new("test.toml"), text).unwrap();
                match registry::build(&file) {
                    Err(SceneError::EffectNotInModel { owners, model, .. }) => {
                        assert_eq!(model, m.name);
                        assert!(owners.contains(other.name), "{owners}");
                    }
                    Err(e) => panic!("{} with `{effect}`: {e}", m.name),
                    Ok(_) => panic!("{} accepted `{effect}`", m.name),
                }
            }
        }
    }
}

#[test]
fn every_model_refuses_an_unknown_effect_and_lists_its_own() {
    for m in MODELS {
        let text = format!("model = \"{}\"\n[effects]\nwobble = {{}}\n", m.name);
        let err = common::scene(&text).err().expect("refused").to_string();
        assert!(err.contains("unknown effect `wobble`"), "{err}");
        for e in m.effects {
            assert!(err.contains(&format!("`{e}`")), "{}: {err}", m.name);
        }
    }
}

#[test]
fn every_model_has_a_name_a_line_and_distinct_effects() {
    let mut names: Vec<&str> = MODELS.iter().map(|m| m.name).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), MODELS.len(), "two models share a name");
    for m in MODELS {
        assert!(!m.about.is_empty(), "{}", m.name);
        let mut e = m.effects.to_vec();
        e.sort_unstable();
        e.dedup();
        assert_eq!(e.len(), m.effects.len(), "{} lists an effect twice", m.name);
    }
}
