//! include/alsm.h must be exactly what cbindgen generates from this crate now, and hold
//! nothing but the C API.

use std::path::PathBuf;

/// The repository root, where cbindgen.toml and include/ are.
fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("ffi/ is in the repository")
        .to_path_buf()
}

/// `header` with each line (without its newline) that `fix` rewrites replaced.
fn rewrite_lines(header: &str, fix: impl Fn(&str) -> Option<String>) -> String {
    let mut out = String::with_capacity(header.len() + 64);
    for line in header.split_inclusive('\n') {
        let body = line.trim_end_matches('\n');
        match fix(body) {
            Some(f) => {
                out.push_str(&f);
                out.push_str(&line[body.len()..]);
            }
            None => out.push_str(line),
        }
    }
    out
}

/// `#define NAME -N` as `#define NAME (-N)`: a negative value in parentheses, so that the
/// macro expands safely anywhere (`x-ALSM_ERR_NULL` is not `x--1`). cbindgen 0.29.4 prints a
/// negative constant bare and drops parentheses written in Rust.
fn parenthesise_negative_defines(header: &str) -> String {
    rewrite_lines(header, |body| {
        let (name, value) = body.strip_prefix("#define ")?.split_once(' ')?;
        let digits = value.strip_prefix('-')?;
        (!digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()))
            .then(|| format!("#define {name} ({value})"))
    })
}

/// A `// text` comment that cbindgen 0.29.4 puts after `#endif` and `}` (its C++ guards) as
/// `/* text */`, so that the header is C89 (`-std=c89 -pedantic-errors` refuses `//`).
fn c89_comments(header: &str) -> String {
    rewrite_lines(header, |body| {
        let (code, text) = body.split_once("// ")?;
        (body.starts_with('#') || body.starts_with('}')).then(|| format!("{code}/* {text} */"))
    })
}

fn generated() -> String {
    let config = cbindgen::Config::from_file(root().join("cbindgen.toml")).expect("cbindgen.toml");
    let bindings = cbindgen::Builder::new()
        .with_crate(env!("CARGO_MANIFEST_DIR"))
        .with_config(config)
        .generate()
        .expect("cbindgen generates the header");
    let mut out = Vec::new();
    bindings.write(&mut out);
    c89_comments(&parenthesise_negative_defines(
        &String::from_utf8(out).unwrap(),
    ))
}

#[test]
#[cfg_attr(miri, ignore)] // runs cargo metadata
fn committed_header_is_fresh() {
    let committed = std::fs::read_to_string(root().join("include/alsm.h")).unwrap();
    let fresh = generated();
    if std::env::var_os("ALSM_BLESS").is_some() {
        std::fs::write(root().join("include/alsm.h"), &fresh).unwrap();
        return;
    }
    assert!(
        committed == fresh,
        "include/alsm.h is stale: run `ALSM_BLESS=1 cargo test -p alsm-ffi --test header`"
    );
}

#[test]
#[cfg_attr(miri, ignore)]
fn header_holds_only_the_c_api() {
    let header = std::fs::read_to_string(root().join("include/alsm.h")).unwrap();
    for line in header.lines() {
        if let Some(rest) = line.strip_prefix("#define ") {
            assert!(rest.starts_with("ALSM_"), "non-API define leaked: {line}");
        }
        if let Some(rest) = line.strip_prefix("typedef struct ") {
            assert!(rest.starts_with("alsm_"), "non-API type leaked: {line}");
        }
    }
    for f in [
        "alsm_init",
        "alsm_step",
        "alsm_reward",
        "alsm_predict",
        "ALSM_STATE_SIZE",
    ] {
        assert!(header.contains(f), "{f} missing");
    }
}

/// `ALSM_STATUS_CODES`, the Rust-only list the fuzzers and tests check return codes against,
/// holds exactly the status codes the header defines (ALSM_OK and every ALSM_ERR_*).
#[test]
#[cfg_attr(miri, ignore)]
fn the_status_code_list_is_the_headers() {
    let header = std::fs::read_to_string(root().join("include/alsm.h")).unwrap();
    let mut defined: Vec<i32> = header
        .lines()
        .filter_map(|l| l.strip_prefix("#define "))
        .filter(|d| d.starts_with("ALSM_ERR_") || d.starts_with("ALSM_OK "))
        .map(|d| {
            let value = d.split_whitespace().nth(1).unwrap();
            value
                .trim_matches(|c| c == '(' || c == ')')
                .parse()
                .unwrap()
        })
        .collect();
    defined.sort_unstable();
    let mut listed = alsm_ffi::ALSM_STATUS_CODES.to_vec();
    listed.sort_unstable();
    assert_eq!(defined, listed);
    assert!(defined.len() > 10, "{defined:?}");
}

/// Every negative define is in parentheses, and nothing else changed by that.
#[test]
fn negative_defines_are_parenthesised() {
    let text = "#define ALSM_ERR_NULL -1\n#define ALSM_OK 0\n#define ALSM_X (1 << 2)\n-1\n";
    assert_eq!(
        parenthesise_negative_defines(text),
        "#define ALSM_ERR_NULL (-1)\n#define ALSM_OK 0\n#define ALSM_X (1 << 2)\n-1\n"
    );
}

/// C++ guard comments become C comments, and nothing else changes.
#[test]
fn guard_comments_become_c89_comments() {
    let text = "#endif // __cplusplus\n}  // extern \"C\"\n * see https://x\nint a; // kept\n";
    assert_eq!(
        c89_comments(text),
        "#endif /* __cplusplus */\n}  /* extern \"C\" */\n * see https://x\nint a; // kept\n"
    );
}

/// The header compiles as C89 with every pedantic warning an error (a C compiler on the
/// host is needed: `cc`).
#[test]
#[cfg_attr(miri, ignore)] // runs the C compiler
fn header_is_c89() {
    let dir = std::env::temp_dir().join(format!("alsm-c89-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let src = dir.join("c89.c");
    std::fs::write(&src, "#include \"alsm.h\"\nint main(void) { return 0; }\n").unwrap();
    let out = std::process::Command::new("cc")
        .args([
            "-std=c89",
            "-pedantic-errors",
            "-Wall",
            "-Werror",
            "-fsyntax-only",
            "-I",
        ])
        .arg(root().join("include"))
        .arg(&src)
        .output()
        .expect("cc runs");
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
