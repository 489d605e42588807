//! `--svg PATH` means the same on every command that draws: the figure as SVG,
//! with or without its PNG.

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
    // Checked before the work, like every output path.
    let o = common::shaken(
        &["lattice", "dispersion", "--svg", "/proc/no/such/dir/x.svg"],
        &d,
    );
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("/proc/no/such/dir"));
    std::fs::remove_dir_all(&d).unwrap();
}
