//! SIGINT, SIGTERM and SIGHUP: remove the temporary files of the writes in
//! progress, then exit with the conventional status 128 + signal number
//! (130 for Ctrl-C, 143 for `kill`). An output is replaced only by an
//! atomic rename, so an interrupted run leaves every output as it was and
//! no `.NAME.<pid>.<n>.tmp` behind.

use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
use signal_hook::iterator::Signals;
use std::path::PathBuf;
use std::sync::Mutex;

/// Folders removed, with their contents, when a signal stops the process
/// (the studio's scratch folder).
static FOLDERS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Removes `folder` if a signal stops the process.
pub fn remove_on_exit(folder: PathBuf) {
    FOLDERS
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .push(folder);
}

/// Starts the thread that waits for the signals. Without it (if the
/// handlers cannot be installed) the default action still stops the
/// process; only the temporary-file cleanup is lost, so that is not fatal.
pub fn install() {
    let Ok(mut signals) = Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        return;
    };
    let _ = std::thread::Builder::new()
        .name("signals".into())
        .spawn(move || {
            if let Some(signal) = signals.forever().next() {
                meshfilter_io::remove_temporary_files();
                for folder in FOLDERS.lock().unwrap_or_else(|e| e.into_inner()).iter() {
                    let _ = std::fs::remove_dir_all(folder);
                }
                std::process::exit(128 + signal);
            }
        });
}

/// Restores the default action of SIGPIPE, which Rust's runtime ignores:
/// a command whose output is piped into a reader that stops early
/// (`meshfilter compare a b | head -2`) then ends quietly, as other Unix
/// tools do, instead of panicking at a failed `println!`. Not for the
/// studio (its sockets are written with MSG_NOSIGNAL anyway, but it stays
/// as it is).
pub fn default_sigpipe() {
    // SAFETY: setting a signal's disposition to SIG_DFL touches no memory
    // of this process; it happens before any thread of the command writes.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
