//! Children with a deadline: every process a test starts is a [`Proc`], which is stopped
//! (SIGTERM, then SIGKILL to its whole process group) and reaped when it is dropped, so a test
//! that panics leaves nothing running, and whose waits take a limit past which the child is
//! stopped and the test fails showing what it was waiting for and what the child printed.

use std::io::Read;
use std::os::unix::process::CommandExt;
use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus, Output, Stdio};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long a child is given between SIGTERM and SIGKILL (a launcher stops its processes and
/// writes its timing in that time).
const GRACE: Duration = Duration::from_secs(10);
/// How long the output of a child that exited is still read (a grandchild that outlived it
/// may hold the pipe open; what came until then is kept).
const DRAIN: Duration = Duration::from_secs(10);
/// The poll period of the waits.
const POLL: Duration = Duration::from_millis(20);
/// At most this much of a log file is shown in a failure message (its end).
const LOG_TAIL: usize = 20_000;

/// A pipe of the child read to its end in a thread, so that a full pipe never blocks it.
struct Drain {
    buf: Arc<Mutex<Vec<u8>>>,
    thread: Option<JoinHandle<()>>,
}

impl Drain {
    fn start(pipe: Option<impl Read + Send + 'static>) -> Drain {
        let buf = Arc::new(Mutex::new(Vec::new()));
        let thread = pipe.map(|mut p| {
            let b = buf.clone();
            std::thread::spawn(move || {
                let mut chunk = [0u8; 8192];
                while let Ok(n) = p.read(&mut chunk) {
                    if n == 0 {
                        break;
                    }
                    b.lock()
                        .unwrap_or_else(|e| e.into_inner())
                        .extend_from_slice(&chunk[..n]);
                }
            })
        });
        Drain { buf, thread }
    }

    /// What was read so far.
    fn text(&self) -> String {
        String::from_utf8_lossy(&self.buf.lock().unwrap_or_else(|e| e.into_inner())).into_owned()
    }

    /// Waits at most `within` for the pipe's end, then takes what was read.
    fn finish(&mut self, within: Duration) -> Vec<u8> {
        if let Some(t) = self.thread.take() {
            let t0 = Instant::now();
            while !t.is_finished() && t0.elapsed() < within {
                std::thread::sleep(POLL);
            }
            if t.is_finished() {
                let _ = t.join();
            }
        }
        std::mem::take(&mut *self.buf.lock().unwrap_or_else(|e| e.into_inner()))
    }
}

/// A child process of a test, with a deadline on every wait; stopped and reaped when dropped.
///
/// Started by [`Proc::spawn`] (or [`Guarded::start`]), it leads a process group of its own, so
/// a launcher is stopped together with every process it started; its piped stdout and stderr
/// are read as it runs. It also gets SIGTERM if the test process dies (a Ctrl-C of
/// `cargo test`), which a launcher answers by stopping its run.
pub struct Proc {
    child: Child,
    what: String,
    group: bool,
    status: Option<ExitStatus>,
    stdout: Drain,
    stderr: Drain,
    log: Option<PathBuf>,
}

impl std::fmt::Debug for Proc {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Proc")
            .field("pid", &self.child.id())
            .field("what", &self.what)
            .field("status", &self.status)
            .finish()
    }
}

impl Proc {
    /// Starts `cmd` as the leader of a new process group (named in messages by its command
    /// line), SIGTERM its parent-death signal.
    pub fn spawn(cmd: &mut Command) -> Proc {
        let what = format!("{cmd:?}");
        cmd.process_group(0);
        // SAFETY: prctl is async-signal-safe; it only sets this child's parent-death signal.
        unsafe {
            cmd.pre_exec(|| {
                if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM) != 0 {
                    return Err(std::io::Error::last_os_error());
                }
                Ok(())
            });
        }
        let child = cmd
            .spawn()
            .unwrap_or_else(|e| panic!("{what} does not start: {e}"));
        Proc::adopt(child, what)
    }

    /// Guards a child started otherwise (in a pty's session, say); its process group is
    /// stopped with it when it leads one.
    pub fn adopt(mut child: Child, what: impl Into<String>) -> Proc {
        let pid = child.id() as libc::pid_t;
        // SAFETY: getpgid has no preconditions; the child is ours and not yet reaped.
        let group = unsafe { libc::getpgid(pid) } == pid;
        let (stdout, stderr) = (
            Drain::start(child.stdout.take()),
            Drain::start(child.stderr.take()),
        );
        Proc {
            child,
            what: what.into(),
            group,
            status: None,
            stdout,
            stderr,
            log: None,
        }
    }

    /// A file the child writes its output to, shown when a wait for it fails.
    pub fn log(mut self, path: impl Into<PathBuf>) -> Proc {
        self.log = Some(path.into());
        self
    }

    /// Its process id.
    pub fn id(&self) -> u32 {
        self.child.id()
    }

    /// Whether the child exited (without reaping it: its pid, and its group's, stay reserved).
    fn exited(&self) -> bool {
        if self.status.is_some() {
            return true;
        }
        // SAFETY: waitid on our own child with WNOWAIT only reads its state; the siginfo is
        // zeroed memory of the right type.
        unsafe {
            let mut info: libc::siginfo_t = std::mem::zeroed();
            let r = libc::waitid(
                libc::P_PID,
                self.child.id() as libc::id_t,
                &mut info,
                libc::WEXITED | libc::WNOHANG | libc::WNOWAIT,
            );
            r == 0 && info.si_pid() != 0
        }
    }

    /// Its exit status, if it exited (reaped then).
    pub fn try_wait(&mut self) -> Option<ExitStatus> {
        if self.status.is_none() && self.exited() {
            self.status = Some(self.child.wait().expect("wait for an exited child"));
        }
        self.status
    }

    /// Its output, with its status: waits at most `limit` for it to exit; past that it is
    /// stopped and the test fails naming it, the limit and what it printed.
    pub fn wait_timeout(mut self, limit: Duration) -> Output {
        let t0 = Instant::now();
        while self.try_wait().is_none() {
            if t0.elapsed() > limit {
                self.stop();
                panic!(
                    "{}: still running after {limit:?} (stopped)\n{}",
                    self.what,
                    self.output_so_far()
                );
            }
            std::thread::sleep(POLL);
        }
        Output {
            status: self.status.expect("exited"),
            stdout: self.stdout.finish(DRAIN),
            stderr: self.stderr.finish(DRAIN),
        }
    }

    /// What it printed so far (its piped stdout and stderr, the end of its log file).
    pub fn output_so_far(&self) -> String {
        let mut s = format!(
            "stdout:\n{}\nstderr:\n{}",
            self.stdout.text(),
            self.stderr.text()
        );
        if let Some(p) = &self.log {
            let text =
                std::fs::read_to_string(p).unwrap_or_else(|e| format!("({}: {e})", p.display()));
            let mut from = text.len().saturating_sub(LOG_TAIL);
            while !text.is_char_boundary(from) {
                from += 1;
            }
            s += &format!("\n{}:\n{}", p.display(), &text[from..]);
        }
        s
    }

    /// Sends `sig` to the child alone (not reaped yet, so the pid is still its own).
    fn signal(&self, sig: i32) {
        // SAFETY: kill(2) on our own unreaped child.
        unsafe {
            libc::kill(self.child.id() as libc::pid_t, sig);
        }
    }

    /// Stops the child unless it has been reaped: SIGTERM to it (a launcher then stops its
    /// run), SIGKILL to its process group (or to it) after [`GRACE`], then reaps it.
    fn stop(&mut self) {
        if self.status.is_some() {
            return;
        }
        if !self.exited() {
            self.signal(libc::SIGTERM);
            let t0 = Instant::now();
            while !self.exited() && t0.elapsed() < GRACE {
                std::thread::sleep(POLL);
            }
        }
        // The leader is alive or a zombie: its pid, and so its group id, are still reserved.
        if self.group {
            // SAFETY: kill(2) on the process group this child leads.
            unsafe {
                libc::kill(-(self.child.id() as libc::pid_t), libc::SIGKILL);
            }
        } else if !self.exited() {
            self.signal(libc::SIGKILL);
        }
        self.status = self.child.wait().ok();
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        self.stop();
    }
}

/// Starting a [`Command`] as a guarded child.
pub trait Guarded {
    /// Starts it as a [`Proc`].
    fn start(&mut self) -> Proc;
    /// Runs it to its end as [`Command::output`] does (stdin empty, stdout and stderr
    /// captured), at most `limit`: past it the child is stopped and the test fails.
    fn output_within(&mut self, limit: Duration) -> Output;
}

impl Guarded for Command {
    fn start(&mut self) -> Proc {
        Proc::spawn(self)
    }

    fn output_within(&mut self, limit: Duration) -> Output {
        self.stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        Proc::spawn(self).wait_timeout(limit)
    }
}
