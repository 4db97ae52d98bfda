//! The pictures as a reader gets them: text in the one embedded font (SVG text as glyph
//! outlines, none outside the canvas), axes that end at 100 %, the chance line and the
//! notes that explain the whiskers, colour bars, distinct object names; and `plot` drawing
//! from the CSVs exactly what the sweep drew.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

mod support;
use support::bin;

/// A fresh, empty scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    support::scratch("figures", name)
}

fn run(cmd: &mut Command) -> String {
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The value of attribute `name` in `tag` (the text between `<` and `>`).
fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    Some(&tag[start..start + tag[start..].find('"')?])
}

/// An SVG's canvas size and its strings: each outlined string's label and the points of
/// its outline.
struct Svg {
    size: (f64, f64),
    strings: Vec<(String, Vec<(f64, f64)>)>,
    text: String,
}

fn read_svg(path: &Path) -> Svg {
    let text = fs::read_to_string(path).unwrap();
    let head = &text[..text.find('>').unwrap()];
    let num = |n: &str| attr(head, n).unwrap().parse::<f64>().unwrap();
    let size = (num("width"), num("height"));
    let mut strings = Vec::new();
    for tag in text.split('<').filter(|t| t.starts_with("path ")) {
        let Some(label) = attr(tag, "aria-label") else {
            continue;
        };
        let nums: Vec<f64> = attr(tag, "d")
            .unwrap()
            .split(|c: char| c.is_ascii_alphabetic() || c == ' ')
            .filter(|s| !s.is_empty())
            .map(|s| s.parse().unwrap())
            .collect();
        assert_eq!(nums.len() % 2, 0, "{label}: odd number of coordinates");
        let points = nums.chunks(2).map(|p| (p[0], p[1])).collect();
        let label = label
            .replace("&lt;", "<")
            .replace("&gt;", ">")
            .replace("&quot;", "\"")
            .replace("&amp;", "&");
        strings.push((label, points));
    }
    Svg {
        size,
        strings,
        text,
    }
}

impl Svg {
    fn labels(&self) -> Vec<&str> {
        self.strings.iter().map(|(l, _)| l.as_str()).collect()
    }

    fn has(&self, label: &str) -> bool {
        self.labels().contains(&label)
    }
}

/// Every string is drawn as outlines (no `<text>`, which would need a font on the
/// reader's machine), and every outline lies on the canvas.
fn assert_outlined_inside(name: &str, svg: &Svg) {
    assert!(!svg.text.contains("<text"), "{name}: a text element");
    assert!(svg.strings.len() > 10, "{name}: too few strings");
    for (label, points) in &svg.strings {
        if label.trim().is_empty() {
            continue;
        }
        assert!(!points.is_empty(), "{name}: '{label}' has no outline");
        for &(x, y) in points {
            assert!(
                (0.0..=svg.size.0).contains(&x) && (0.0..=svg.size.1).contains(&y),
                "{name}: '{label}' reaches ({x}, {y}), off the {:?} canvas",
                svg.size
            );
        }
    }
}

/// The PNG's width and height, from its header.
fn png_size(path: &Path) -> (f64, f64) {
    let b = fs::read(path).unwrap();
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "{} is a PNG", path.display());
    let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]) as f64;
    (be(16), be(20))
}

/// A bar chart's y axis: whole numbers from 0 to 100 and nothing above; the chance line
/// in the legend and drawn; the whiskers explained.
fn assert_bar_chart(name: &str, svg: &Svg) {
    for tick in ["0", "20", "40", "60", "80", "100"] {
        assert!(svg.has(tick), "{name}: no tick {tick}");
    }
    for l in svg.labels() {
        assert!(
            l.parse::<f64>().map_or(true, |v| v <= 100.0),
            "{name}: tick {l} above 100"
        );
        assert!(!l.ends_with(".0"), "{name}: tick {l}");
    }
    assert!(svg.has("chance"), "{name}: no chance in the legend");
    assert!(
        svg.text.contains("stroke=\"#C81E1E\""),
        "{name}: no chance line drawn"
    );
    // What the whiskers are: the bootstrap interval held to the pooled reaches' Wilson one.
    for words in [
        "whiskers: 95 % interval of that mean, bootstrap",
        "Wilson interval",
    ] {
        assert!(
            svg.labels().iter().any(|l| l.contains(words)),
            "{name}: the whiskers are not explained ({words})"
        );
    }
}

fn results() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../results")
}

#[test]
fn the_committed_results_draw_fit_to_publish() {
    let out = scratch("results");
    let said = run(bin().arg("plot").arg(results()).arg("--out").arg(&out));
    assert!(said.contains("10 pictures"), "{said}");
    run(bin()
        .arg("plot")
        .arg(results().join("improved"))
        .arg("--out")
        .arg(&out));
    for name in [
        "fig10",
        "compare",
        "heatmap_A",
        "heatmap_B",
        "heatmap_C",
        "heatmap_D",
    ] {
        let svg = read_svg(&out.join(format!("{name}.svg")));
        assert_outlined_inside(name, &svg);
        assert_eq!(
            png_size(&out.join(format!("{name}.png"))),
            svg.size,
            "{name}"
        );
        if name.starts_with("heatmap") {
            for tick in ["0", "25", "50", "75", "100", "chance"] {
                assert!(svg.has(tick), "{name}: colour bar lacks {tick}");
            }
        } else {
            assert_bar_chart(name, &svg);
        }
    }
    // The committed pictures are what this code draws from the committed CSVs.
    for (dir, name) in [
        ("", "fig10"),
        ("", "heatmap_A"),
        ("", "heatmap_D"),
        ("improved", "compare"),
    ] {
        for ext in ["svg", "png"] {
            let f = format!("{name}.{ext}");
            assert!(
                fs::read(out.join(&f)).unwrap() == fs::read(results().join(dir).join(&f)).unwrap(),
                "results/{dir}/{f} is stale: redraw it with `alsm-sim plot`"
            );
        }
    }
    let d = read_svg(&out.join("heatmap_D.svg"));
    assert!(d.has("Each cell: mean success over 3 repetitions. Chance (4 objects): 25 %."));
}

#[test]
fn plot_draws_from_the_csv_what_the_sweep_drew() {
    let root = scratch("replot");
    let (sweep, again) = (root.join("sweep"), root.join("again"));
    run(bin()
        .args(["reproduce", "--reps", "2", "--settings", "C"])
        .args([
            "--learn-secs",
            "3",
            "--test-secs",
            "3",
            "--seed",
            "9",
            "--out",
        ])
        .arg(&sweep));
    run(bin().arg("plot").arg(&sweep).arg("--out").arg(&again));
    for f in ["heatmap_C.svg", "heatmap_C.png", "fig10.svg", "fig10.png"] {
        assert!(
            fs::read(sweep.join(f)).unwrap() == fs::read(again.join(f)).unwrap(),
            "{f} differs"
        );
    }
    let o = bin().arg("plot").arg(&root).output().unwrap();
    assert!(!o.status.success(), "a directory without CSVs is refused");
    assert!(String::from_utf8_lossy(&o.stderr).contains("neither runs.csv nor compare.csv"));
}

#[test]
fn a_rendered_reach_names_every_object_once() {
    let out = scratch("render");
    run(bin()
        .args(["render", "--setting", "D", "--seed", "3"])
        .args(["--learn-secs", "20", "--test-secs", "8", "--out"])
        .arg(&out));
    for f in ["scene", "outputs"] {
        let svg = read_svg(&out.join(format!("{f}.svg")));
        assert_outlined_inside(f, &svg);
        let names = [
            "0: red mug",
            "1: blue star",
            "2: green ball",
            "3: magenta mug",
        ];
        for n in names {
            let count = svg.labels().iter().filter(|l| **l == n).count();
            assert_eq!(count, 1, "{f}: '{n}' appears {count} times");
        }
        assert!(!svg.labels().iter().any(|l| l.contains("Mug")), "{f}");
    }
}
