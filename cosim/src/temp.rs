//! Private temporary folders (extracted `.fmu` and `.ssp` archives) that go away on every path
//! out of the process the master controls: drop (normal end and every error), and SIGINT or
//! SIGTERM once [`remove_on_signals`] is installed.
//!
//! Every live folder is registered in a process-wide list; the signal handler runs on its own
//! thread (signal-hook's iterator, so no work happens inside the signal context), removes the
//! listed folders and exits with 128 + the signal number (130 for SIGINT, 143 for SIGTERM), as a
//! shell reports a process killed by that signal.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

fn registry() -> &'static Mutex<Vec<PathBuf>> {
    static LIVE: OnceLock<Mutex<Vec<PathBuf>>> = OnceLock::new();
    LIVE.get_or_init(|| Mutex::new(Vec::new()))
}

/// A temporary folder, removed with its contents on drop.
#[derive(Debug)]
pub struct TempFolder {
    dir: tempfile::TempDir,
}

impl TempFolder {
    /// Creates a folder named `<prefix>XXXXXX` in the system's temporary directory.
    pub fn new(prefix: &str) -> std::io::Result<TempFolder> {
        Self::registered(tempfile::Builder::new().prefix(prefix).tempdir()?)
    }

    /// Creates a folder named `<prefix>XXXXXX` in `parent` (to be renamed into place beside
    /// it: a rename does not cross file systems).
    pub fn new_in(parent: &Path, prefix: &str) -> std::io::Result<TempFolder> {
        Self::registered(tempfile::Builder::new().prefix(prefix).tempdir_in(parent)?)
    }

    /// Lists `dir` among the live folders.
    fn registered(dir: tempfile::TempDir) -> std::io::Result<TempFolder> {
        if let Ok(mut live) = registry().lock() {
            live.push(dir.path().to_path_buf());
        }
        Ok(TempFolder { dir })
    }

    /// The folder's path.
    pub fn path(&self) -> &Path {
        self.dir.path()
    }
}

impl Drop for TempFolder {
    /// Unlists the folder; the `TempDir` removes it right after (best effort: a folder that
    /// cannot be removed is not worth a panic in drop).
    fn drop(&mut self) {
        if let Ok(mut live) = registry().lock() {
            live.retain(|p| p != self.dir.path());
        }
    }
}

/// The paths of the folders alive now.
pub fn live_folders() -> Vec<PathBuf> {
    registry().lock().map(|l| l.clone()).unwrap_or_default()
}

/// Installs (once per process) the SIGINT/SIGTERM handler that removes the live folders and
/// exits with 130 or 143. Call it from a program's `main`, not from a library.
pub fn remove_on_signals() -> std::io::Result<()> {
    static INSTALLED: OnceLock<()> = OnceLock::new();
    if INSTALLED.get().is_some() {
        return Ok(());
    }
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])?;
    std::thread::Builder::new()
        .name("cosim-signals".into())
        .spawn(move || {
            if let Some(signal) = signals.forever().next() {
                // The exit skips destructors: every live folder is removed here.
                let live = registry().lock().map(|mut l| std::mem::take(&mut *l));
                for folder in live.unwrap_or_default() {
                    let _ = std::fs::remove_dir_all(folder);
                }
                std::process::exit(128 + signal);
            }
        })?;
    let _ = INSTALLED.set(());
    Ok(())
}
