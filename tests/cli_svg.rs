//! `--svg PATH` means the same on every command that draws: the figure as SVG,
//! with or without its PNG; `--png` writes PNG. Paths are checked before the
//! work, and a `--png` path naming an SVG or an `--svg` path that does not are
//! refused.

mod common;

#[test]
fn every_drawing_command_writes_its_figure_as_svg() {
    let d = common::scratch("cli-svg");
    let runs: [&[&str]; 4] = [
        &[
            "lattice",
            "dispersion",
            "--k1",
            "1",
            "--k2",
            "0.5",
            "--svg",
            "a.svg",
        ],
        &["shallow", "neutral", "--points", "8", "--svg", "b.svg"],
        &["shallow", "dispersion", "--svg", "c.svg"],
        &["ball", "orbit", "--gamma", "3.5", "--svg", "d.svg"],
    ];
    for (args, name) in runs.iter().zip(["a.svg", "b.svg", "c.svg", "d.svg"]) {
        let o = common::shaken(args, &d);
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let svg = std::fs::read_to_string(d.join(name)).expect(name);
        assert!(svg.contains("<svg") && svg.contains("</svg>"), "{args:?}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains(&format!("wrote {name}"))
                || String::from_utf8_lossy(&o.stderr).contains(&format!("wrote ./{name}")),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    // The validation and work-precision figures too, beside their PNG.
    for (args, svg, png) in [
        (
            &["validate", "onset", "--png", "on.png", "--svg", "on.svg"][..],
            "on.svg",
            "on.png",
        ),
        (
            &["cost", "lattice", "--png", "cl.png", "--svg", "cl.svg"][..],
            "cl.svg",
            "cl.png",
        ),
        (
            &[
                "validate",
                "sh",
                "--png",
                "sp.png",
                "--svg",
                "sp.svg",
                "--smax-png",
                "sm.png",
                "--smax-svg",
                "sm.svg",
            ][..],
            "sm.svg",
            "sp.png",
        ),
    ] {
        let o = common::shaken(args, &d);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(&format!("wrote {svg}")), "{args:?}: {err}");
        let text = std::fs::read_to_string(d.join(svg)).expect(svg);
        assert!(text.starts_with("<svg"), "{args:?}");
        let bytes = std::fs::read(d.join(png)).expect(png);
        assert!(bytes.starts_with(b"\x89PNG"), "{args:?}: --png writes PNG");
    }
    // A path in the wrong format is refused before the work, naming the flag.
    for (args, needle) in [
        (
            &["validate", "onset", "--png", "x.svg"][..],
            "`--png x.svg`: --png writes a PNG; give an SVG path to --svg",
        ),
        (
            &["cost", "edmd", "--svg", "x.png"][..],
            "`--svg x.png`: --svg writes an SVG, so its path must end in .svg",
        ),
        (
            &["ball", "orbit", "--gamma", "3.5", "--png", "x.svg"][..],
            "--png writes a PNG",
        ),
        (
            &["shallow", "neutral", "--svg", "x.png"][..],
            "--svg writes an SVG",
        ),
        (
            &["validate", "sh", "--smax-png", "x.svg"][..],
            "`--smax-png x.svg`: --smax-png writes a PNG; give an SVG path to --smax-svg",
        ),
    ] {
        let o = common::shaken(args, &d);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && err.contains(needle),
            "{args:?}: {err}"
        );
        assert!(!d.join("x.svg").exists() && !d.join("x.png").exists());
    }
    // `cost edmd` runs minutes of EDMD: a bad figure path fails at once.
    let o = common::shaken(&["cost", "edmd", "--svg", "/proc/no/such/dir/x.svg"], &d);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("/proc/no/such/dir"));
    // Checked before the work, like every output path.
    let o = common::shaken(
        &["lattice", "dispersion", "--svg", "/proc/no/such/dir/x.svg"],
        &d,
    );
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("/proc/no/such/dir"));
    std::fs::remove_dir_all(&d).unwrap();
}
