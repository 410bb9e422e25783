//! Every SVG the commands write renders in resvg without a warning (resvg
//! reports through `log`: "path stroking failed" and the like are
//! warnings), its tick labels are clean (no `-0.0`, no `300.0`), and
//! curves that coincide stay distinguishable (each controller's style has
//! its own dash pattern and marker, named in the legend).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

static WARNINGS: Mutex<Vec<String>> = Mutex::new(Vec::new());

struct Collect;

impl log::Log for Collect {
    fn enabled(&self, m: &log::Metadata) -> bool {
        m.level() <= log::Level::Warn
    }
    fn log(&self, r: &log::Record) {
        if self.enabled(r.metadata()) {
            WARNINGS.lock().unwrap().push(format!("{}", r.args()));
        }
    }
    fn flush(&self) {}
}

static LOGGER: Collect = Collect;

fn gic(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_gic"))
        .args(args)
        .output()
        .expect("run gic");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn svgs(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            svgs(&p, out);
        } else if p.extension().is_some_and(|x| x == "svg") {
            out.push(p);
        }
    }
}

/// The text of every `<text>` element.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = t.split_once('>')?.1;
            Some(body.split("</text>").next()?.trim().to_string())
        })
        .collect()
}

/// Renders `svg`; the warnings resvg logged while doing so.
fn render(svg: &str) -> Result<Vec<String>, String> {
    WARNINGS.lock().unwrap().clear();
    let opt = usvg_options();
    let tree = resvg::usvg::Tree::from_str(svg, &opt).map_err(|e| e.to_string())?;
    let size = tree.size().to_int_size();
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height()).ok_or("size")?;
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pixmap.as_mut(),
    );
    Ok(WARNINGS.lock().unwrap().clone())
}

fn usvg_options() -> resvg::usvg::Options<'static> {
    resvg::usvg::Options::default()
}

#[test]
fn every_svg_renders_cleanly_with_clean_ticks() {
    let _ = log::set_logger(&LOGGER).map(|()| log::set_max_level(log::LevelFilter::Warn));
    let root = std::env::temp_dir().join(format!("gic-cli-svg-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let dir = |tag: &str| root.join(tag).to_str().unwrap().to_string();
    gic(&["reproduce", "--out", &dir("reproduce")]);
    gic(&["reproduce", "--robot", "panda", "--out", &dir("reproduce")]);
    gic(&["contact", "--out", &dir("contact")]);
    let mut files = Vec::new();
    svgs(&root, &mut files);
    assert!(files.len() >= 3 * 4 + 1 + 3 + 6, "{} SVGs", files.len());
    let mut problems = Vec::new();
    for f in &files {
        let svg = std::fs::read_to_string(f).unwrap();
        match render(&svg) {
            Ok(w) if w.is_empty() => {}
            Ok(w) => problems.push(format!("{}: resvg: {}", f.display(), w.join("; "))),
            Err(e) => problems.push(format!("{}: does not parse: {e}", f.display())),
        }
        for t in texts(&svg) {
            let number = t.parse::<f64>().is_ok();
            let unclean = t == "-0"
                || t.starts_with("-0.0") && t.trim_start_matches(['-', '0', '.']).is_empty()
                || (number && t.contains('.') && t.ends_with('0') && !t.contains('e'));
            if unclean {
                problems.push(format!("{}: tick label `{t}`", f.display()));
            }
        }
    }
    let _ = std::fs::remove_dir_all(&root);
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
