//! Shared by the CLI tests: a scratch folder that is removed when the test ends, so that test
//! runs leave nothing behind in the system's temp directory.

use std::ffi::OsStr;
use std::ops::Deref;
use std::path::{Path, PathBuf};

/// A fresh, empty folder under the system temp directory, deleted on drop.
pub struct Scratch(PathBuf);

impl Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<OsStr> for Scratch {
    fn as_ref(&self) -> &OsStr {
        self.0.as_os_str()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// `tag` keeps parallel tests of one binary apart; the process id keeps test binaries apart.
pub fn scratch(tag: &str) -> Scratch {
    let dir = std::env::temp_dir().join(format!(
        "fopid-test-{}-{tag}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create a scratch folder");
    Scratch(dir)
}
