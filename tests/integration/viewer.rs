//! `tpps view` opens and draws under Xvfb (CI installs it), saves a
//! screenshot, and reloads its file on change, keeping the last good solid.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// An X server of our own for the test's lifetime.
struct Xvfb {
    child: Child,
    display: String,
}

impl Xvfb {
    fn start() -> Xvfb {
        // Tests run in parallel threads of one process: each takes its own
        // range of display numbers.
        static NEXT: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
        let slot = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let base = 50 + (std::process::id() % 40) * 10 + slot * 200;
        let n = (base..base + 10)
            .find(|n| {
                !Path::new(&format!("/tmp/.X11-unix/X{n}")).exists()
                    && !Path::new(&format!("/tmp/.X{n}-lock")).exists()
            })
            .expect("a free display number");
        let child = Command::new("Xvfb")
            .args([
                format!(":{n}"),
                "-screen".into(),
                "0".into(),
                "1024x768x24".into(),
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("Xvfb runs (install the xvfb package)");
        let socket = PathBuf::from(format!("/tmp/.X11-unix/X{n}"));
        let start = Instant::now();
        while !socket.exists() {
            assert!(
                start.elapsed() < Duration::from_secs(20),
                "Xvfb did not start"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
        Xvfb {
            child,
            display: format!(":{n}"),
        }
    }

    fn tpps(&self, args: &[&str]) -> Command {
        let mut cmd = common::tpps_command();
        cmd.args(args)
            .env("DISPLAY", &self.display)
            .env_remove("WAYLAND_DISPLAY");
        cmd
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tpps-viewer-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn viewer_opens_draws_and_saves_what_render_draws() {
    let x = Xvfb::start();
    let size = ["--width", "160", "--height", "120"];
    for (file, look) in [
        ("examples/tetrahedron.tpps", &[][..]),
        ("examples/ball.tpps", &["--section", "y = 0.5"][..]),
        // A scene: its solids in one pass, each in its colour.
        ("examples/scenes/stair.tpps", &["--section", "x = 0.6"][..]),
    ] {
        let shot = temp("shot.png");
        let out = x
            .tpps(&[&["view", file, "--frames", "3"][..], &size, look].concat())
            .arg("--screenshot")
            .arg(&shot)
            .output()
            .unwrap();
        common::assert_succeeded(&out);
        let seen = tpps::render::Image::load_png(&shot).unwrap();
        let rendered = temp("rendered.png");
        let out = x
            .tpps(&[&["render", file, "--gpu", "-o"][..]].concat())
            .arg(&rendered)
            .args(size)
            .args(look)
            .output()
            .unwrap();
        assert!(out.status.success());
        let expected = tpps::render::Image::load_png(&rendered).unwrap();
        assert!(
            seen == expected,
            "{file} {look:?}: the viewer shows the solid as tpps render draws it"
        );
    }
}

/// A small viewer of `file` that runs until killed, its stderr piped.
fn watch(x: &Xvfb, file: &std::path::Path) -> std::process::Child {
    x.tpps(&[
        "view", "--width", "64", "--height", "48", "--frames", "100000",
    ])
    .arg(file)
    .stderr(Stdio::piped())
    .spawn()
    .unwrap()
}

#[test]
fn viewer_keeps_the_last_good_solid_and_reloads_fixes() {
    let x = Xvfb::start();
    let file = temp("live.tpps");
    let good = std::fs::read_to_string(common::root().join("examples/tetrahedron.tpps")).unwrap();
    std::fs::write(&file, &good).unwrap();
    let mut child = watch(&x, &file);
    std::thread::sleep(Duration::from_millis(1500));
    std::fs::write(&file, "M = A*u +\n").unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    std::fs::remove_file(&file).unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    std::fs::write(&file, good.replace("D = (4, 2, 7)", "D = (4, 2, 9)")).unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    let alive = child.try_wait().unwrap().is_none();
    let _ = child.kill();
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        alive,
        "the viewer survives a broken and a deleted file: {stderr}"
    );
    assert!(
        stderr.contains("E0001"),
        "the syntax error is reported: {stderr}"
    );
    assert!(stderr.contains("keeping the last good solid"), "{stderr}");
    assert!(
        stderr.contains("reloaded"),
        "the fixed file is reloaded: {stderr}"
    );
}

/// A scene whose part lives in another folder: a save of the imported file
/// reloads the scene too, a broken one is reported as the file's own.
#[test]
fn viewer_reloads_on_saves_of_an_imported_file() {
    let x = Xvfb::start();
    let folder = temp("imports");
    let _ = std::fs::remove_dir_all(&folder);
    std::fs::create_dir_all(folder.join("parts")).unwrap();
    let part = folder.join("parts/post.tpps");
    let post = "part post(x) { M = (x + 0.2*u, 0.2*v, w) }\n";
    std::fs::write(&part, post).unwrap();
    let scene = folder.join("scene.tpps");
    std::fs::write(
        &scene,
        "import \"parts/post.tpps\"\nsolid a = post(0)\nsolid b = post(1)\n",
    )
    .unwrap();
    let mut child = watch(&x, &scene);
    std::thread::sleep(Duration::from_millis(1500));
    std::fs::write(&part, "part post(x) { M = (x + 0.2*u, 0.2*v,\n").unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    std::fs::write(&part, post.replace("w)", "2*w)")).unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    let alive = child.try_wait().unwrap().is_none();
    let _ = child.kill();
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(alive, "the viewer stays open: {stderr}");
    assert!(
        stderr.contains("parts/post.tpps") && stderr.contains("keeping the last good solid"),
        "the broken import is reported: {stderr}"
    );
    assert!(
        stderr.contains("reloaded"),
        "the fixed import reloads the scene: {stderr}"
    );
    std::fs::remove_dir_all(&folder).unwrap();
}

/// A file with errors opens (one can start a file in the viewer and write
/// it live): its diagnostics are shown, and the first save that compiles
/// shows the solid.
#[test]
fn viewer_opens_a_broken_file_and_waits_for_a_fix() {
    let x = Xvfb::start();
    let file = temp("starting.tpps");
    std::fs::write(&file, "A = (0, 0, 0)\nM = A*u +\n").unwrap();
    let mut child = watch(&x, &file);
    std::thread::sleep(Duration::from_millis(1500));
    let good = std::fs::read_to_string(common::root().join("examples/prism.tpps")).unwrap();
    std::fs::write(&file, good).unwrap();
    std::thread::sleep(Duration::from_millis(2000));
    let alive = child.try_wait().unwrap().is_none();
    let _ = child.kill();
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(alive, "the viewer stays open on a broken file: {stderr}");
    assert!(
        stderr.contains("E0001"),
        "its diagnostics are shown: {stderr}"
    );
    assert!(stderr.contains("not compiled yet"), "{stderr}");
    assert!(stderr.contains(": compiled"), "the fix is shown: {stderr}");
    // The controls name only the keys that work here (no section).
    assert!(
        stderr.contains("Q: quit") && !stderr.contains("[ ]"),
        "{stderr}"
    );
}

#[test]
fn without_a_display_the_viewer_says_so_in_one_line() {
    let out = common::tpps_command()
        .args(["view", "examples/ball.tpps"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("no display"), "{stderr}");
}
