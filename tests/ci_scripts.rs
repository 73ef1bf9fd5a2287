//! The README's test command sets the machine up itself: `tests/run-all.sh` runs the three
//! install scripts before building, and they do nothing when everything is there (no pip
//! run while a venv's stamp matches its requirements, no apt-get while the packages are
//! installed); without root a missing package is one line saying what to install.
//! Run in a scratch copy of the scripts with logging stand-ins for cargo, apt-get,
//! dpkg-query, id, sudo, the venvs' python, wine, the mingw-w64 compiler, qemu-aarch64, the
//! aarch64 cross compiler and the Windows and aarch64 build and test scripts.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

struct Scratch {
    dir: tempfile::TempDir,
}

impl Scratch {
    /// The scripts and requirements files in a scratch tree; stand-ins in `bin/`;
    /// `missing` Debian packages reported as not installed; `uid` from `id -u`.
    fn new(missing: &[&str], uid: u32) -> Scratch {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        for f in [
            "tests/run-all.sh",
            ".ci/install-system.sh",
            ".ci/install-python.sh",
            ".ci/install-tools.sh",
            "tests/python/requirements.txt",
            "tests/python/requirements-container.txt",
            "benches/pymoo/requirements.txt",
        ] {
            std::fs::create_dir_all(d.join(f).parent().unwrap()).unwrap();
            std::fs::copy(Path::new(ROOT).join(f), d.join(f)).unwrap();
        }
        let log = d.join("log");
        let stub = |path: PathBuf, body: &str| {
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(
                &path,
                format!("#!/bin/sh\necho \"$0 $*\" >> '{}'\n{body}\n", log.display()),
            )
            .unwrap();
            let mut perm = std::fs::metadata(&path).unwrap().permissions();
            std::os::unix::fs::PermissionsExt::set_mode(&mut perm, 0o755);
            std::fs::set_permissions(&path, perm).unwrap();
        };
        stub(d.join("bin/cargo"), "exit 0");
        stub(d.join("bin/apt-get"), "exit 0");
        stub(d.join("bin/sudo"), "exit 1");
        stub(d.join("bin/id"), &format!("echo {uid}"));
        let missing = missing.join(" ");
        stub(
            d.join("bin/dpkg-query"),
            &format!(
                "for a; do pkg=$a; done\nfor p in {missing}; do [ \"$pkg\" = \"$p\" ] && exit 1; done\nprintf 'install ok installed'"
            ),
        );
        stub(d.join(".venv/bin/python"), "exit 0");
        stub(d.join(".venv-container/bin/python"), "exit 0");
        stub(d.join(".tools/bin/fmi-sim"), "exit 0");
        // Wine and the cross compiler "installed": the Windows steps run (as stand-ins).
        stub(d.join("bin/wine"), "exit 0");
        stub(d.join("bin/x86_64-w64-mingw32-gcc"), "exit 0");
        stub(d.join(".ci/build-windows.sh"), "exit 0");
        stub(d.join("tests/windows/run.sh"), "exit 0");
        // The same for qemu and the aarch64 cross compiler.
        stub(d.join("bin/qemu-aarch64"), "exit 0");
        stub(d.join("bin/aarch64-linux-gnu-gcc"), "exit 0");
        stub(d.join(".ci/build-aarch64.sh"), "exit 0");
        stub(d.join("tests/aarch64/run.sh"), "exit 0");
        Scratch { dir }
    }

    fn run(&self, script: &str) -> (Output, String) {
        let d = self.dir.path();
        let _ = std::fs::remove_file(d.join("log"));
        let out = Command::new("bash")
            .arg(d.join(script))
            .env("PATH", format!("{}:/usr/bin:/bin", d.join("bin").display()))
            .output()
            .unwrap();
        let log = std::fs::read_to_string(d.join("log")).unwrap_or_default();
        (out, log)
    }
}

fn position(log: &str, needle: &str) -> usize {
    log.lines()
        .position(|l| l.contains(needle))
        .unwrap_or_else(|| panic!("no {needle:?} in\n{log}"))
}

#[test]
fn the_test_command_sets_up_first_and_then_passes_through() {
    let s = Scratch::new(&[], 0);
    let (out, log) = s.run("tests/run-all.sh");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // set-up before the build, then the build, the Rust and the Python tests
    let checks = position(&log, "dpkg-query");
    let pip = position(
        &log,
        "-m pip install -q --disable-pip-version-check -r tests/python/requirements.txt",
    );
    let build = position(&log, "cargo run -p fmu-build --release");
    let test = position(&log, "cargo test --workspace --release");
    let pytest = position(&log, "-m pytest tests/python -q");
    // the win64 DLL and the aarch64 library before packaging, their tests last
    let windows_build = position(&log, ".ci/build-windows.sh");
    let windows_tests = position(&log, "tests/windows/run.sh");
    let aarch64_build = position(&log, ".ci/build-aarch64.sh");
    let aarch64_tests = position(&log, "tests/aarch64/run.sh");
    assert!(
        checks < pip && pip < windows_build && windows_build < build,
        "{log}"
    );
    assert!(pip < aarch64_build && aarch64_build < build, "{log}");
    assert!(
        build < test && test < pytest && pytest < windows_tests,
        "{log}"
    );
    assert!(pytest < aarch64_tests, "{log}");
    assert!(!log.contains("apt-get"), "{log}");
    // everything there now: no pip, no apt-get, straight to the build
    let (out, log) = s.run("tests/run-all.sh");
    assert!(out.status.success());
    assert!(!log.contains("pip") && !log.contains("apt-get"), "{log}");
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // changed requirements: that venv is brought up to date again
    let req = s.dir.path().join("tests/python/requirements.txt");
    let mut text = std::fs::read_to_string(&req).unwrap();
    text.push_str("# changed\n");
    std::fs::write(&req, text).unwrap();
    let (_, log) = s.run(".ci/install-python.sh");
    assert!(log.contains(".venv/bin/python -m pip install"), "{log}");
    assert!(!log.contains(".venv-container/bin/python"), "{log}");
}

#[test]
fn missing_packages_are_installed_as_root_and_named_in_one_line_otherwise() {
    let (out, log) = Scratch::new(&["libtbb12"], 0).run(".ci/install-system.sh");
    assert!(out.status.success());
    assert!(
        log.contains("apt-get install -y -qq --no-install-recommends libtbb12"),
        "{log}"
    );
    let (out, log) = Scratch::new(&["libtbb12", "gcc"], 1000).run(".ci/install-system.sh");
    assert_eq!(out.status.code(), Some(1));
    assert!(!log.contains("apt-get"), "{log}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("apt-get install libtbb12 gcc"), "{err}");
}
