//! Shell completions and manual pages come from the clap definitions.

use std::process::Command;

fn shaken(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_shaken"))
        .args(args)
        .output()
        .expect("run shaken")
}

#[test]
fn completions_name_the_subcommands() {
    for shell in ["bash", "zsh", "fish"] {
        let out = shaken(&["completions", shell]);
        assert!(
            out.status.success(),
            "{shell}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8(out.stdout).unwrap();
        for word in ["edmd", "fluctuations", "validate", "swift-hohenberg"] {
            assert!(text.contains(word), "{shell} completions lack {word}");
        }
    }
    let out = shaken(&["completions", "tcsh"]);
    assert!(!out.status.success());
}

#[test]
fn man_pages_for_every_command() {
    let dir = std::env::temp_dir().join(format!("shaken-man-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = shaken(&["-q", "man", "--out", dir.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for page in ["shaken.1", "shaken-edmd-run.1", "shaken-validate-sh.1"] {
        let text =
            std::fs::read_to_string(dir.join(page)).unwrap_or_else(|e| panic!("{page}: {e}"));
        assert!(text.contains(".TH"), "{page} is not a roff page");
    }
    let _ = std::fs::remove_dir_all(&dir);
    let top = shaken(&["man"]);
    assert!(top.status.success() && String::from_utf8_lossy(&top.stdout).contains("shaken"));
}
