//! The layers of docs/architecture.md, checked on the source: every `crate::<module>` path
//! in a top-level module's files must name the module itself or one it may import. An
//! import that points up a layer (the export layer naming a model, the physics naming the
//! controller, the online stage naming the offline one) fails here with the file and line.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

/// Who may import whom, bottom layer first; `cli` (the command line) may use everything.
const ALLOWED: &[(&str, &[&str])] = &[
    ("terramechanics", &[]),
    ("fmi", &[]),
    ("fmi2", &["fmi"]),
    ("fmi3", &["fmi"]),
    ("master", &[]),
    ("control", &["terramechanics"]),
    ("vehicle", &["terramechanics"]),
    (
        "fmus",
        &[
            "fmi",
            "fmi2",
            "fmi3",
            "terramechanics",
            "control",
            "vehicle",
            "online",
        ],
    ),
    ("offline", &["terramechanics", "control"]),
    ("online", &["terramechanics", "control"]),
    (
        "sim",
        &["terramechanics", "control", "vehicle", "master", "online"],
    ),
    (
        "cli",
        &[
            "terramechanics",
            "control",
            "vehicle",
            "master",
            "sim",
            "offline",
            "online",
        ],
    ),
];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The code of a line without its `//` comment (string literals holding `//` are rare
/// enough in this tree that a path inside one would only make the check stricter).
fn code(line: &str) -> &str {
    line.find("//").map_or(line, |i| &line[..i])
}

/// Every top-level module named by a `crate::` path on this line, including the members of
/// a `use crate::{a, b::c}` group.
fn named_modules(line: &str) -> Vec<String> {
    let mut found = Vec::new();
    let mut rest = line;
    while let Some(i) = rest.find("crate::") {
        // `$crate::` in a macro is the defining crate's path from the macro's own module.
        let is_macro_path = rest[..i].ends_with('$');
        rest = &rest[i + "crate::".len()..];
        if is_macro_path {
            continue;
        }
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            for item in group[..end].split(',') {
                let name: String = item
                    .trim()
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() {
                    found.push(name);
                }
            }
        } else {
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            found.push(name);
        }
    }
    found
}

fn violations(src: &Path) -> Vec<String> {
    let allowed: BTreeMap<&str, &[&str]> = ALLOWED.iter().copied().collect();
    // Paths to items at the crate root (the `#[macro_export]` macros) name no layer.
    let is_layer = |name: &str| src.join(name).is_dir();
    let mut bad = Vec::new();
    for entry in fs::read_dir(src).unwrap() {
        let dir = entry.unwrap().path();
        if !dir.is_dir() || dir.file_name().unwrap() == "bin" {
            continue;
        }
        let module = dir.file_name().unwrap().to_str().unwrap().to_owned();
        let Some(may) = allowed.get(module.as_str()) else {
            bad.push(format!(
                "src/{module}/ is not in the layer table of tests/layers.rs and docs/architecture.md"
            ));
            continue;
        };
        let mut files = Vec::new();
        rust_files(&dir, &mut files);
        for file in files {
            let text = fs::read_to_string(&file).unwrap();
            for (n, line) in text.lines().enumerate() {
                for name in named_modules(code(line)) {
                    if name != module && is_layer(&name) && !may.contains(&name.as_str()) {
                        bad.push(format!(
                            "{}:{}: {module} imports crate::{name}, which it may not ({module} may import: {})",
                            file.strip_prefix(src.parent().unwrap()).unwrap().display(),
                            n + 1,
                            if may.is_empty() { "nothing".to_string() } else { may.join(", ") }
                        ));
                    }
                }
            }
        }
    }
    bad
}

#[test]
fn every_import_points_down_a_layer() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let bad = violations(&src);
    assert!(
        bad.is_empty(),
        "imports against the layers:\n{}",
        bad.join("\n")
    );
}

#[test]
fn the_check_sees_plain_grouped_and_nested_paths_and_skips_comments_and_macro_paths() {
    assert_eq!(named_modules("use crate::fmus::REGISTRY;"), ["fmus"]);
    assert_eq!(
        named_modules("use crate::{control::Setpoint, offline};"),
        ["control", "offline"]
    );
    assert_eq!(
        named_modules("let x = crate::offline::a(crate::sim::b);"),
        ["offline", "sim"]
    );
    assert!(named_modules("$crate::fmi2::exports::instantiate(").is_empty());
    assert!(named_modules(code("let a = 1; // see crate::fmus")).is_empty());
    // a planted upward import in a scratch tree is reported with its file and line
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("src");
    fs::create_dir_all(src.join("terramechanics")).unwrap();
    fs::create_dir_all(src.join("control")).unwrap();
    fs::write(
        src.join("terramechanics/mod.rs"),
        "//! physics\nuse crate::control::Setpoint;\ncrate::export_fmi2!(R);\n",
    )
    .unwrap();
    let bad = violations(&src);
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert!(
        bad[0].contains("src/terramechanics/mod.rs:2") && bad[0].contains("crate::control"),
        "{}",
        bad[0]
    );
}
