//! The WebGPU page in a real headless Chromium (CI installs
//! `chromium-headless-shell`; WebGPU runs on SwiftShader there): the
//! exported page draws what `tpps render` draws, and `tpps serve` brings
//! each save, or its diagnostics, to an open page.

use crate::common;

use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStderr, Command, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::{Duration, Instant};

/// How long a page may take to draw on SwiftShader (the shader's first
/// compile is most of it).
const PAGE_TIMEOUT: Duration = Duration::from_secs(300);
/// The canvas: the window's size (device pixel ratio 1), 4:3 as the page's
/// framing.
const WIDTH: u32 = 320;
const HEIGHT: u32 = 240;

/// A headless Chromium on one page, killed when dropped, and the console
/// lines the page wrote that start with `tpps:` (and its errors).
struct Browser {
    child: Child,
    lines: Receiver<String>,
    _profile: PathBuf,
}

impl Browser {
    fn open(url: &str, profile: PathBuf) -> Browser {
        let _ = std::fs::remove_dir_all(&profile);
        let mut child = Command::new("chromium-headless-shell")
            .args([
                "--headless",
                "--no-sandbox",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--enable-unsafe-webgpu",
                "--enable-features=Vulkan",
                "--use-vulkan=swiftshader",
                "--use-webgpu-adapter=swiftshader",
                "--enable-logging=stderr",
                "--force-device-scale-factor=1",
                &format!("--window-size={WIDTH},{HEIGHT}"),
                &format!("--user-data-dir={}", profile.display()),
                url,
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("chromium-headless-shell runs (install the chromium-headless-shell package)");
        let lines = console(child.stderr.take().unwrap());
        Browser {
            child,
            lines,
            _profile: profile,
        }
    }

    /// The next console line of the page's that starts with `prefix`;
    /// panics on a `tpps: error` line, a JavaScript error or the timeout.
    fn wait_for(&self, prefix: &str) -> String {
        let start = Instant::now();
        loop {
            let left = PAGE_TIMEOUT.saturating_sub(start.elapsed());
            let line = self
                .lines
                .recv_timeout(left)
                .unwrap_or_else(|_| panic!("no `{prefix}` from the page in {PAGE_TIMEOUT:?}"));
            assert!(!line.starts_with("tpps: error"), "the page failed: {line}");
            assert!(
                !line.starts_with("Uncaught"),
                "the page's script failed: {line}"
            );
            if line.starts_with(prefix) {
                return line;
            }
        }
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The page's console messages, as Chromium logs them to stderr:
/// `[…:INFO:CONSOLE:N] "message", source: …`.
fn console(stderr: ChildStderr) -> Receiver<String> {
    let (sender, lines) = channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            let Some(at) = line.find(":CONSOLE") else {
                continue;
            };
            let Some(open) = line[at..].find("] \"").map(|k| at + k + 3) else {
                continue;
            };
            let close = line.rfind("\", source:").unwrap_or(line.len());
            if sender
                .send(line[open..close.max(open)].to_string())
                .is_err()
            {
                return;
            }
        }
    });
    lines
}

/// The pixels of a `tpps: pixels W H BASE64` line, as an image.
fn pixels(line: &str) -> tpps::render::Image {
    let mut words = line.split(' ').skip(2);
    let width: u32 = words.next().unwrap().parse().unwrap();
    let height: u32 = words.next().unwrap().parse().unwrap();
    let data = base64(words.next().unwrap());
    assert_eq!(data.len(), (4 * width * height) as usize);
    tpps::render::Image {
        width,
        height,
        rgba: data,
    }
}

/// Standard base64 (the page's `btoa`), decoded.
fn base64(text: &str) -> Vec<u8> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64: {c}"),
    };
    let digits: Vec<u8> = text.bytes().filter(|&c| c != b'=').map(value).collect();
    digits
        .chunks(4)
        .flat_map(|chunk| {
            let n = chunk
                .iter()
                .enumerate()
                .fold(0u32, |n, (k, &d)| n | (d as u32) << (18 - 6 * k));
            let bytes = n.to_be_bytes();
            bytes[1..chunk.len()].to_vec()
        })
        .collect()
}

/// Pixels whose colour differs from `b`'s by more than a few levels.
fn differing(a: &tpps::render::Image, b: &tpps::render::Image) -> usize {
    a.rgba
        .chunks(4)
        .zip(b.rgba.chunks(4))
        .filter(|(p, q)| p.iter().zip(q.iter()).any(|(x, y)| x.abs_diff(*y) > 3))
        .count()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tpps-page-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The exported page of an example (`examples/{path}.tpps`, compiled with
/// `options`), opened from a file, draws what `tpps render` draws with them
/// at its size, the silhouette's few pixels aside, and says so on the
/// console without an error; its picture.
fn page_draws_what_render_draws(path: &str, options: &[&str]) -> tpps::render::Image {
    let name = path.rsplit('/').next().unwrap();
    let dir = scratch(name);
    let example = common::root().join(format!("examples/{path}.tpps"));
    let example = example.to_str().unwrap();
    let page = dir.join(format!("{name}.html"));
    let compile = [example, "--target", "html", "-o", page.to_str().unwrap()];
    common::assert_succeeded(&common::tpps(
        &[&["compile"], &compile[..], options].concat(),
    ));
    let browser = Browser::open(
        &format!("file://{}?readback", page.display()),
        dir.join("profile"),
    );
    let frame = browser.wait_for("tpps: frame");
    assert_eq!(frame, format!("tpps: frame 1 {WIDTH}x{HEIGHT} {name}"));
    let drawn = pixels(&browser.wait_for("tpps: pixels"));
    drop(browser);
    let rendered = dir.join("rendered.png");
    let (width, height) = (WIDTH.to_string(), HEIGHT.to_string());
    let render = [
        example,
        "--gpu",
        "--pipeline",
        "fullscreen",
        "--width",
        &width,
        "--height",
        &height,
        "-o",
        rendered.to_str().unwrap(),
    ];
    common::assert_succeeded(&common::tpps(&[&["render"], &render[..], options].concat()));
    let rendered = tpps::render::Image::load_png(&rendered).unwrap();
    let background = [204, 204, 204];
    let covered = drawn
        .rgba
        .chunks(4)
        .filter(|p| p[..3] != background)
        .count();
    assert!(
        covered > (WIDTH * HEIGHT / 20) as usize,
        "the page drew the solid ({covered} pixels)"
    );
    let wrong = differing(&drawn, &rendered);
    assert!(
        wrong <= (WIDTH * HEIGHT / 100) as usize,
        "{name}: {wrong} of {} pixels differ from `tpps render`",
        WIDTH * HEIGHT
    );
    drawn
}

/// A scene: each solid a draw of its shape's `fs_embed` in one pass, cut.
#[test]
fn exported_page_of_a_scene_draws_what_render_draws() {
    let drawn = page_draws_what_render_draws("scenes/stair", &["--section", "x = 0.6"]);
    drawn
        .save_png(&common::root().join("target/page-scene-screenshot.png"))
        .unwrap();
}

#[test]
fn exported_page_of_planes_draws_what_render_draws() {
    page_draws_what_render_draws("tetrahedron", &[]);
}

/// A curved solid, cut: the page's picture is the README's screenshot
/// (`target/page-screenshot.png`, copied to `docs/gallery/page.png`).
#[test]
fn exported_page_of_a_cut_ball_draws_what_render_draws() {
    let drawn = page_draws_what_render_draws("ball", &["--section", "z = 0.5"]);
    drawn
        .save_png(&common::root().join("target/page-screenshot.png"))
        .unwrap();
}

/// A server on a free loopback port, killed when dropped.
struct Serve {
    child: Child,
    address: String,
}

impl Serve {
    fn start(file: &Path) -> Serve {
        let mut child = common::tpps_command()
            .args(["serve", file.to_str().unwrap(), "--port", "0"])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut stderr = BufReader::new(child.stderr.take().unwrap());
        let mut line = String::new();
        stderr.read_line(&mut line).unwrap();
        // "serving FILE at http://127.0.0.1:PORT/ (…)"
        let address = line
            .split_whitespace()
            .find_map(|w| w.strip_prefix("http://"))
            .unwrap_or_else(|| panic!("serve says where: {line}"))
            .trim_end_matches('/')
            .to_string();
        // Keep reading, so the server never blocks on a full pipe.
        std::thread::spawn(move || std::io::copy(&mut stderr, &mut std::io::sink()));
        Serve { child, address }
    }

    /// The raw answer to a GET of `path` with this Host header.
    fn get(&self, path: &str, host: &str) -> String {
        let mut stream = std::net::TcpStream::connect(&self.address).unwrap();
        write!(stream, "GET {path} HTTP/1.1\r\nHost: {host}\r\n\r\n").unwrap();
        let mut answer = String::new();
        stream.read_to_string(&mut answer).unwrap();
        answer
    }
}

impl Drop for Serve {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// `tpps serve` answers on loopback with the page and nothing else, and an
/// open page redraws on a save and shows the diagnostics of a broken one.
#[test]
fn served_page_follows_the_file() {
    let dir = scratch("serve");
    let file = dir.join("solid.tpps");
    let tetrahedron =
        std::fs::read_to_string(common::root().join("examples/tetrahedron.tpps")).unwrap();
    std::fs::write(&file, &tetrahedron).unwrap();
    std::fs::write(dir.join("secret.txt"), "not for the page").unwrap();
    let server = Serve::start(&file);
    assert!(
        server.address.starts_with("127.0.0.1:"),
        "{}",
        server.address
    );
    let host = server.address.clone();
    let page = server.get("/", &host);
    assert!(page.starts_with("HTTP/1.1 200"), "{page}");
    assert!(page.contains("tpps-live"));
    for (path, status) in [
        ("/secret.txt", "404"),
        ("/../secret.txt", "403"),
        ("/%2e%2e/%2e%2e/etc/passwd", "403"),
        ("/solid.tpps", "404"),
    ] {
        let answer = server.get(path, &host);
        assert!(
            answer.starts_with(&format!("HTTP/1.1 {status}")),
            "{path}: {answer}"
        );
        assert!(!answer.contains("not for the page"));
    }
    let elsewhere = server.get("/", "attacker.example:80");
    assert!(elsewhere.starts_with("HTTP/1.1 403"), "{elsewhere}");

    let browser = Browser::open(&format!("http://{host}/?readback"), dir.join("profile"));
    browser.wait_for("tpps: frame 1");
    let first = pixels(&browser.wait_for("tpps: pixels"));
    // A save that changes the solid: the page draws it.
    let taller = tetrahedron.replace("D = (4, 2, 7)", "D = (4, 2, 12)");
    assert_ne!(taller, tetrahedron, "the edit changes the solid");
    std::fs::write(&file, taller).unwrap();
    browser.wait_for("tpps: frame 2");
    let second = pixels(&browser.wait_for("tpps: pixels"));
    assert!(
        differing(&first, &second) > 100,
        "the saved solid looks different"
    );
    // A broken save: the page shows its diagnostics.
    std::fs::write(&file, "M = A*u +\n").unwrap();
    let diagnostics = browser.wait_for("tpps: diagnostics");
    assert!(diagnostics.contains("error"), "{diagnostics}");
}
