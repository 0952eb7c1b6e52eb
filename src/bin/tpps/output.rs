//! Writing what a command makes: stdout, files, and a progress bar.

use crate::Failure;
use std::io::IsTerminal;
use std::path::Path;
use std::process::ExitCode;
use tpps::render;

/// Writes to stdout. A reader that left early (a closed pipe, `| head`)
/// ends the command quietly and successfully, as Unix tools do; any other
/// failure is an error.
pub(crate) fn write_stdout(bytes: &[u8]) -> Result<(), String> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(bytes).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => std::process::exit(0),
        result => result.map_err(|e| format!("cannot write to stdout: {e}")),
    }
}

/// `println!` through [`write_stdout`].
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::output::write_stdout(format!("{}\n", format_args!($($arg)*)).as_bytes())
    };
}

/// Writes a compiled file to `output`, or to stdout (not binary to a
/// terminal).
pub(crate) fn write_output(
    output: Option<&Path>,
    bytes: &[u8],
    binary: bool,
) -> Result<ExitCode, Failure> {
    match output {
        Some(out) => std::fs::write(out, bytes)
            .map_err(|e| format!("cannot write `{}`: {e}", out.display()))?,
        None if binary && std::io::stdout().is_terminal() => {
            return Err(
                "SPIR-V is binary: give an output file with -o, or pipe stdout"
                    .to_string()
                    .into(),
            )
        }
        None => write_stdout(bytes)?,
    }
    Ok(ExitCode::SUCCESS)
}

/// Refuses an output whose folder does not exist, or that is a folder,
/// before any work is done (the write would fail after the render).
pub(crate) fn writable(output: &Path) -> Result<(), String> {
    match output.parent() {
        _ if output.is_dir() => Err(format!(
            "cannot write `{}`: it is a folder",
            output.display()
        )),
        Some(folder) if !folder.as_os_str().is_empty() && !folder.is_dir() => Err(format!(
            "cannot write `{}`: the folder `{}` does not exist",
            output.display(),
            folder.display()
        )),
        _ => Ok(()),
    }
}

/// A progress bar on stderr for a long render: drawn on a terminal once the
/// render has taken a second, never elsewhere.
pub(crate) struct Bar {
    pub(crate) bar: std::sync::Arc<std::sync::Mutex<Option<indicatif::ProgressBar>>>,
    pub(crate) unit: &'static str,
}

impl Bar {
    pub(crate) fn new(unit: &'static str) -> Bar {
        Bar {
            bar: Default::default(),
            unit,
        }
    }

    /// The render's progress, `total` steps, reported to this bar.
    pub(crate) fn progress(&self, total: u64) -> render::Progress {
        let (bar, unit) = (self.bar.clone(), self.unit);
        let start = std::time::Instant::now();
        let terminal = std::io::stderr().is_terminal();
        render::Progress::new(total, move |done, total| {
            if !terminal || start.elapsed() < std::time::Duration::from_secs(1) {
                return;
            }
            let mut bar = bar.lock().unwrap_or_else(|e| e.into_inner());
            let bar = bar.get_or_insert_with(|| {
                let style = indicatif::ProgressStyle::with_template(&format!(
                    "{{elapsed_precise}} [{{bar:40}}] {{pos}}/{{len}} {unit}, {{eta}} left"
                ))
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
                .progress_chars("=> ");
                indicatif::ProgressBar::new(total).with_style(style)
            });
            bar.set_position(done);
        })
    }

    /// Clears the bar, if one was drawn.
    pub(crate) fn finish(&self) {
        if let Some(bar) = self.bar.lock().unwrap_or_else(|e| e.into_inner()).take() {
            bar.finish_and_clear();
        }
    }
}
