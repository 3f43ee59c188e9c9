//! A pseudo-terminal for the tests of `pilot-human`: a child in a new session whose controlling
//! terminal is the pty's slave side, the test typing on the master side as a person would (a
//! held key is its auto-repeat) and reading the screen.

use std::fs::File;
use std::io::{Read, Write};
use std::os::fd::FromRawFd;
use std::os::unix::process::CommandExt;
use std::path::PathBuf;
use std::process::Stdio;

use crate::Proc;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// A pseudo-terminal's master side, with everything the child printed so far.
pub struct Pty {
    master: File,
    slave_path: PathBuf,
    screen: Arc<Mutex<Vec<u8>>>,
}

impl Pty {
    /// A 110x40 pty.
    pub fn open() -> Pty {
        // SAFETY: libc pty calls on a descriptor this function owns; the name buffer is
        // large enough and NUL-terminated by ptsname_r.
        unsafe {
            let fd = libc::posix_openpt(libc::O_RDWR | libc::O_NOCTTY);
            assert!(fd >= 0, "posix_openpt");
            assert_eq!(libc::grantpt(fd), 0);
            assert_eq!(libc::unlockpt(fd), 0);
            let mut name = [0 as libc::c_char; 128];
            assert_eq!(libc::ptsname_r(fd, name.as_mut_ptr(), name.len()), 0);
            let ws = libc::winsize {
                ws_row: 40,
                ws_col: 110,
                ws_xpixel: 0,
                ws_ypixel: 0,
            };
            assert_eq!(libc::ioctl(fd, libc::TIOCSWINSZ, &ws), 0);
            let slave_path = std::ffi::CStr::from_ptr(name.as_ptr())
                .to_string_lossy()
                .into_owned()
                .into();
            Pty {
                master: File::from_raw_fd(fd),
                slave_path,
                screen: Arc::new(Mutex::new(Vec::new())),
            }
        }
    }

    /// Starts `cmd` in a new session on the pty's slave side and keeps draining its output,
    /// answering the terminal-attributes query as a terminal without the kitty keyboard
    /// protocol does. The session's process group is stopped with the [`Proc`].
    pub fn spawn(&self, mut cmd: std::process::Command) -> Proc {
        let slave = || {
            File::options()
                .read(true)
                .write(true)
                .open(&self.slave_path)
                .expect("pty slave")
        };
        cmd.stdin(Stdio::from(slave()))
            .stdout(Stdio::from(slave()))
            .stderr(Stdio::from(slave()));
        // SAFETY: only async-signal-safe calls between fork and exec.
        unsafe {
            cmd.pre_exec(|| {
                if libc::setsid() < 0 || libc::ioctl(0, libc::TIOCSCTTY, 0) < 0 {
                    return Err(std::io::Error::last_os_error());
                }
                Ok(())
            });
        }
        let what = format!("{cmd:?} (in a pty)");
        let child = cmd
            .spawn()
            .unwrap_or_else(|e| panic!("{what} does not start: {e}"));
        drop(cmd);
        let mut reader = self.master.try_clone().unwrap();
        let mut answer = self.master.try_clone().unwrap();
        let screen = self.screen.clone();
        std::thread::spawn(move || {
            let (mut buf, mut answered) = ([0u8; 4096], 0usize);
            // EIO once every slave descriptor is closed.
            while let Ok(n) = reader.read(&mut buf) {
                if n == 0 {
                    break;
                }
                let mut s = screen.lock().unwrap();
                s.extend_from_slice(&buf[..n]);
                let queries = s.windows(3).filter(|w| *w == b"\x1b[c").count();
                while answered < queries {
                    let _ = answer.write_all(b"\x1b[?62;22c");
                    answered += 1;
                }
            }
        });
        Proc::adopt(child, what)
    }

    /// Everything the child printed so far.
    pub fn text(&self) -> String {
        String::from_utf8_lossy(&self.screen.lock().unwrap()).into_owned()
    }

    /// Waits up to `within` for `what` on the screen.
    pub fn wait_for(&self, what: &str, within: Duration) {
        let t0 = Instant::now();
        while !self.text().contains(what) {
            assert!(
                t0.elapsed() < within,
                "`{what}` never appeared; the screen so far:\n{}",
                self.text()
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Types `bytes` every `every` for `hold` (a held key's auto-repeat).
    pub fn hold(&mut self, bytes: &[u8], hold: Duration, every: Duration) {
        let t0 = Instant::now();
        while t0.elapsed() < hold {
            self.master.write_all(bytes).unwrap();
            std::thread::sleep(every);
        }
    }
}
