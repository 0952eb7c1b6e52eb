//! A solid's page served on the loopback interface, live: each save of the
//! file sends the open pages the new solid, or the diagnostics of a broken
//! save, as server-sent events (`/events`), and the page redraws or shows
//! them, as the native viewer does.
//!
//! It binds 127.0.0.1 only, answers only requests addressed to that host
//! (a page elsewhere cannot reach it through a name that resolves there)
//! and not another site's requests, and serves the page and its events and
//! nothing else: it reads no file but the solid's, a path that climbs out
//! of the folder (`..`) is refused, any other path is not found.

use super::{html, terminal, PageOptions, SolidData};
use serde_json::json;
use std::io::{self, BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::{Duration, SystemTime};

/// What a build of the file gives.
pub struct Built {
    /// The page's data of its solid (or scene) as the options show it, or
    /// its diagnostics as the terminal shows them (its colours as escape
    /// sequences: [`super::terminal`]).
    pub data: Result<SolidData, String>,
    /// The files it read (the file and those it imports): a save of any
    /// is built next.
    pub files: Vec<PathBuf>,
}

/// Checks and compiles the file again.
pub type Build = Box<dyn FnMut(&PageOptions) -> Built + Send>;

/// How often the file is looked at; a save is built once the file has
/// stayed the same for one look (an editor may write it in steps).
const POLL: Duration = Duration::from_millis(100);
/// How often an idle event stream gets a comment, so the streams of
/// closed pages are found and dropped.
const HEARTBEAT: Duration = Duration::from_secs(15);
/// How long a write to a page may block: a page that stops reading is
/// dropped, never waited for.
const WRITE_TIMEOUT: Duration = Duration::from_secs(2);
/// How long a request may take to arrive, and the longest head read.
const REQUEST_TIMEOUT: Duration = Duration::from_secs(5);
const MAX_REQUEST_HEAD: usize = 16 * 1024;
/// Where the page listens for the solid's updates.
const EVENTS: &str = "/events";

/// A bound server, not yet serving.
pub struct Server {
    listener: TcpListener,
    address: SocketAddr,
}

/// The latest event (every page that connects gets it first) and the open
/// event streams.
struct Shared {
    event: String,
    streams: Vec<TcpStream>,
}

impl Server {
    /// Binds 127.0.0.1 at `port` (0: a free port the system picks).
    pub fn bind(port: u16) -> io::Result<Server> {
        let listener = TcpListener::bind(("127.0.0.1", port))?;
        let address = listener.local_addr()?;
        Ok(Server { listener, address })
    }

    /// Where it listens.
    pub fn address(&self) -> SocketAddr {
        self.address
    }

    /// Serves the page of the file at `path` until the process ends:
    /// builds it now and after each save.
    pub fn run(self, path: &Path, options: PageOptions, mut build: Build) -> io::Result<()> {
        // The file is stamped before the first build, so that a save during
        // it is built next; what it imports, once the build has found it.
        let before = stamp(&[path.to_path_buf()]);
        let first = build(&options);
        let files = first.files;
        let mut stamp = stamp(&files);
        if files.first().map(PathBuf::as_path) == Some(path) {
            stamp[0] = before[0];
        }
        let first = event(first.data);
        let shared = Arc::new(Mutex::new(Shared {
            event: first,
            streams: Vec::new(),
        }));
        let watcher = Arc::clone(&shared);
        let page_options = options.clone();
        std::thread::spawn(move || watch(files, stamp, &page_options, build, &watcher));
        let page = html(&options.name, None, Some(EVENTS));
        let host = self.address;
        for stream in self.listener.incoming() {
            let Ok(stream) = stream else { continue };
            let shared = Arc::clone(&shared);
            let page = page.clone();
            std::thread::spawn(move || {
                // A client that went away is no concern of the others.
                let _ = answer(stream, host, &page, &shared);
            });
        }
        Ok(())
    }
}

/// The event a build gives the page.
fn event(built: Result<SolidData, String>) -> String {
    match built {
        Ok(solid) => format!("event: solid\ndata: {}\n\n", solid.to_json()),
        Err(text) => {
            let data = json!({"text": terminal::plain(&text), "html": terminal::html(&text)});
            format!("event: diagnostics\ndata: {data}\n\n")
        }
    }
}

/// What tells a save: each file's modification time and length.
type Stamp = Vec<Option<(SystemTime, u64)>>;

fn stamp(files: &[PathBuf]) -> Stamp {
    files
        .iter()
        .map(|path| {
            std::fs::metadata(path)
                .ok()
                .map(|m| (m.modified().unwrap_or(SystemTime::UNIX_EPOCH), m.len()))
        })
        .collect()
}

/// Looks at the files every [`POLL`]; builds each save and sends it to
/// every open stream (and a heartbeat every [`HEARTBEAT`]). A stream that
/// fails or blocks past [`WRITE_TIMEOUT`] is dropped.
fn watch(
    mut files: Vec<PathBuf>,
    mut built: Stamp,
    options: &PageOptions,
    mut build: Build,
    shared: &Mutex<Shared>,
) {
    let mut seen = built.clone();
    let mut quiet = Duration::ZERO;
    loop {
        std::thread::sleep(POLL);
        quiet += POLL;
        let mut now = stamp(&files);
        let message = if now == seen && now != built {
            built = now.clone();
            let next = build(options);
            if next.files != files {
                // Imports came or went: what was read is stamped now.
                files = next.files;
                now = stamp(&files);
                built = now.clone();
            }
            let event = event(next.data);
            Some((event.clone(), Some(event)))
        } else if quiet >= HEARTBEAT {
            Some((":\n\n".to_string(), None))
        } else {
            None
        };
        seen = now;
        if let Some((text, latest)) = message {
            quiet = Duration::ZERO;
            let mut shared = shared.lock().unwrap_or_else(|e| e.into_inner());
            shared
                .streams
                .retain_mut(|stream| stream.write_all(text.as_bytes()).is_ok());
            if let Some(event) = latest {
                shared.event = event;
            }
        }
    }
}

/// Answers one request: the page at `/`, the event stream at [`EVENTS`].
fn answer(
    mut stream: TcpStream,
    host: SocketAddr,
    page: &str,
    shared: &Mutex<Shared>,
) -> io::Result<()> {
    stream.set_read_timeout(Some(REQUEST_TIMEOUT))?;
    let Some(request) = read_head(&stream)? else {
        return respond(
            &mut stream,
            "400 Bad Request",
            "text/plain",
            b"bad request\n",
        );
    };
    let mut lines = request.lines();
    let mut words = lines.next().unwrap_or_default().split(' ');
    let (method, target) = (
        words.next().unwrap_or_default(),
        words.next().unwrap_or_default(),
    );
    let port = host.port();
    let mut hosts = vec![format!("127.0.0.1:{port}"), format!("localhost:{port}")];
    if port == 80 {
        hosts.extend(["127.0.0.1".to_string(), "localhost".to_string()]);
    }
    let headers: Vec<(&str, &str)> = lines
        .filter_map(|line| line.split_once(':'))
        .map(|(name, value)| (name.trim(), value.trim()))
        .collect();
    let header = |wanted: &str| {
        headers
            .iter()
            .find(|(name, _)| name.eq_ignore_ascii_case(wanted))
            .map(|&(_, value)| value)
    };
    let addressed = header("host").is_some_and(|h| hosts.iter().any(|ours| ours == h));
    // A page of another site may not open the stream (the browser says
    // whose request it is).
    let cross_site = header("sec-fetch-site") == Some("cross-site");
    if !addressed || cross_site {
        return respond(
            &mut stream,
            "403 Forbidden",
            "text/plain",
            b"this server answers only to its loopback address\n",
        );
    }
    if method != "GET" {
        return respond(
            &mut stream,
            "405 Method Not Allowed\r\nAllow: GET",
            "text/plain",
            b"only GET\n",
        );
    }
    let path = decode(target.split(['?', '#']).next().unwrap_or_default());
    if path.split(['/', '\\']).any(|segment| segment == "..") {
        return respond(
            &mut stream,
            "403 Forbidden",
            "text/plain",
            b"outside the solid's folder\n",
        );
    }
    match path.as_str() {
        "/" => respond(
            &mut stream,
            "200 OK",
            "text/html; charset=utf-8",
            page.as_bytes(),
        ),
        EVENTS => {
            stream.set_write_timeout(Some(WRITE_TIMEOUT))?;
            stream.write_all(
                b"HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-store\r\n\r\n",
            )?;
            let mut shared = shared.lock().unwrap_or_else(|e| e.into_inner());
            stream.write_all(shared.event.as_bytes())?;
            shared.streams.push(stream);
            Ok(())
        }
        _ => respond(
            &mut stream,
            "404 Not Found",
            "text/plain",
            b"not found: this server serves the solid's page only\n",
        ),
    }
}

/// The request's head, up to the blank line; None when it is too long or
/// not text.
fn read_head(stream: &TcpStream) -> io::Result<Option<String>> {
    // Read through a limit: a line that never ends ends there.
    let mut reader = BufReader::new(stream).take(MAX_REQUEST_HEAD as u64 + 1);
    let mut head = String::new();
    loop {
        let mut line = String::new();
        if reader.read_line(&mut line)? == 0 {
            return Ok(None);
        }
        head += &line;
        if head.len() > MAX_REQUEST_HEAD {
            return Ok(None);
        }
        if line == "\r\n" || line == "\n" {
            return Ok(Some(head));
        }
    }
}

fn respond(stream: &mut TcpStream, status: &str, kind: &str, body: &[u8]) -> io::Result<()> {
    let head = format!(
        "HTTP/1.1 {status}\r\nContent-Type: {kind}\r\nContent-Length: {}\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n",
        body.len()
    );
    stream.write_all(head.as_bytes())?;
    stream.write_all(body)
}

/// A path with its %XX escapes decoded (bytes that are not UTF-8 as
/// U+FFFD).
fn decode(path: &str) -> String {
    let bytes = path.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut k = 0;
    while k < bytes.len() {
        let hex = bytes
            .get(k + 1..k + 3)
            .filter(|h| h.iter().all(u8::is_ascii_hexdigit))
            .and_then(|h| u8::from_str_radix(std::str::from_utf8(h).ok()?, 16).ok());
        match (bytes[k], hex) {
            (b'%', Some(byte)) => {
                out.push(byte);
                k += 3;
            }
            (byte, _) => {
                out.push(byte);
                k += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    #[test]
    fn escapes_decode() {
        assert_eq!(super::decode("/%2e%2E/a%20b%zz%+1"), "/../a b%zz%+1");
    }
}
