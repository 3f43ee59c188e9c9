//! `pilot-human`: a person flies the rollout. The program takes the `pilot` program's
//! arguments ([`ipc::programs::PeerArgs`]) and answers every plant state through the same
//! loop ([`ipc::answer::answer_states`]: stale and finished states, stamps and `seq` as for
//! the model pilot) with the positions of the controls, which the keyboard ([`input`]) and a
//! gamepad ([`gamepad`]) move; a full-screen terminal display ([`display`], [`terminal`])
//! shows the state at about 20 Hz.
//!
//! Its own crate, not a module of `ipc`: the terminal and input-device crates (crossterm,
//! evdev) stay out of the runtime that the plant and the model pilot link.
//!
//! Threads: the main thread answers states (at the plant's rate); a UI thread reads the keys
//! and draws; a reader thread follows the gamepad. The UI thread enters the full screen only
//! once the first state has arrived: by then the transport's SIGINT/SIGTERM handler is in
//! place, so a signal ends the answering loop, which then puts the terminal back.
#![deny(missing_docs)]

pub mod display;
pub mod gamepad;
pub mod input;
pub mod terminal;

use std::io::Write;
use std::os::fd::AsRawFd;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use bridge::Role;
use bridge::messages::{PilotCommand, PlantState};
use crossterm::event::{self, Event, KeyCode, KeyEvent, KeyEventKind, KeyModifiers};
use crossterm::{cursor, queue, style, terminal as ct};
use ipc::IpcError;
use ipc::answer::answer_states;
use ipc::programs::PeerArgs;
use plant::controls::ControlLimits;
use runtime::RuntimeError;
use runtime::scenario::Scenario;

use crate::gamepad::PadStatus;
use crate::input::{Action, HoldTiming, InputModel, KeyPhase, Rates};

/// The display's refresh period.
pub const FRAME: Duration = Duration::from_millis(50);

/// What the threads share.
#[derive(Debug)]
struct Shared {
    model: Mutex<InputModel>,
    state: Mutex<Option<PlantState>>,
    pad: Arc<Mutex<PadStatus>>,
    /// The first state has arrived: the signal handler is installed.
    started: AtomicBool,
    /// The answering loop is over.
    stop: AtomicBool,
    /// The UI thread could not use the terminal.
    ui_error: Mutex<Option<std::io::Error>>,
    clock: Instant,
}

impl Shared {
    fn now_s(&self) -> f64 {
        self.clock.elapsed().as_secs_f64()
    }
}

/// A poisoned lock still holds usable data (plain numbers): take it.
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// What a key asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeyMeaning {
    /// A control.
    Control(Action),
    /// Stop the run.
    Quit,
}

/// The meaning of a key, if it has one: arrows for the pedals (Left/Right) and the elevator
/// (Up pushes), A/D aileron, Space both brakes, Z/C left/right brake, L the tail-wheel lock,
/// `+` (or `=`) / `-` the power levers up / down a step, R the reverse levers, `]` / `[` the
/// spoiler lever up / down a step, S the spoilers' arming, B the autobrake selector, Q or
/// Ctrl-C quit.
pub fn key_meaning(k: &KeyEvent) -> Option<KeyMeaning> {
    use KeyMeaning::{Control, Quit};
    if k.modifiers.contains(KeyModifiers::CONTROL) {
        return matches!(k.code, KeyCode::Char('c') | KeyCode::Char('C')).then_some(Quit);
    }
    Some(match k.code {
        KeyCode::Left => Control(Action::PedalLeft),
        KeyCode::Right => Control(Action::PedalRight),
        KeyCode::Up => Control(Action::Push),
        KeyCode::Down => Control(Action::Pull),
        KeyCode::Char(c) => match c.to_ascii_lowercase() {
            'a' => Control(Action::RollLeft),
            'd' => Control(Action::RollRight),
            ' ' => Control(Action::BrakeBoth),
            'z' => Control(Action::BrakeLeft),
            'c' => Control(Action::BrakeRight),
            'l' => Control(Action::ToggleTailWheelLock),
            '+' | '=' => Control(Action::PowerUp),
            '-' => Control(Action::PowerDown),
            'r' => Control(Action::ToggleReverse),
            ']' => Control(Action::SpoilerUp),
            '[' => Control(Action::SpoilerDown),
            's' => Control(Action::ToggleSpoilersArmed),
            'b' => Control(Action::CycleAutobrake),
            'q' => Quit,
            _ => return None,
        },
        _ => return None,
    })
}

/// The command answering state `s` with controls `c`, every control field of them
/// ([`runtime::sim::controls_command`]), numbered `seq` and signed by `pid`.
pub fn command(s: &PlantState, c: &plant::controls::Controls, seq: u64, pid: u32) -> PilotCommand {
    PilotCommand {
        tick: s.tick,
        seq,
        pilot_pid: pid,
        ..runtime::sim::controls_command(c)
    }
}

/// Answers every plant state with the human pilot's controls until the plant finishes or a
/// signal (or Q) stops the run.
pub fn run(binary: &str, args: &PeerArgs) -> Result<(), IpcError> {
    let sc = Scenario::load(&args.run.scenario, &args.run.set)?;
    let limits = sc.aircraft.limits;
    // No terminal, no pilot: say so before connecting.
    let tty = |source| RuntimeError::Io {
        path: "/dev/tty (pilot-human needs a terminal)".into(),
        source,
    };
    terminal::open_tty().map_err(tty)?;
    let mut model = InputModel::new(HoldTiming::default(), Rates::default());
    model.set_autobrake_levels(limits.autobrake_levels);
    let shared = Arc::new(Shared {
        model: Mutex::new(model),
        state: Mutex::new(None),
        pad: Arc::new(Mutex::new(PadStatus::default())),
        started: AtomicBool::new(false),
        stop: AtomicBool::new(false),
        ui_error: Mutex::new(None),
        clock: Instant::now(),
    });
    // The helper threads start before the real-time set-up, which they must not inherit.
    let pad = shared.pad.clone();
    let spawn_err = |source| RuntimeError::Thread {
        name: "gamepad",
        source,
    };
    std::thread::Builder::new()
        .name("gamepad".into())
        .spawn(move || match gamepad::find() {
            Some(d) => {
                lock(&pad).name = Some(d.name().unwrap_or("unnamed device").to_string());
                gamepad::read(d, pad);
            }
            None => lock(&pad).name = None,
        })
        .map_err(spawn_err)?;
    let ui_shared = shared.clone();
    let ui_info = UiInfo {
        scenario: sc.name.clone(),
        aircraft: sc.aircraft.name.clone(),
        mode: args.run.mode.as_str(),
        runway_width_ft: sc.runway_width_ft,
        limits,
    };
    let ui = std::thread::Builder::new()
        .name("display".into())
        .spawn(move || ui_thread(&ui_shared, &ui_info))
        .map_err(|source| RuntimeError::Thread {
            name: "display",
            source,
        })?;
    let rt = args.run.apply_rt(&sc, Role::Pilot)?;
    tracing::info!("{binary}: waiting for the plant of run {}", args.run.run_id);
    let pid = std::process::id();
    let mut seq = 0u64;
    let answered = answer_states::<PilotCommand, _>(
        Role::Pilot,
        &args.options(binary, rt.report.clone()),
        |s| {
            let c = {
                let mut m = lock(&shared.model);
                m.advance(shared.now_s());
                m.controls(&limits)
            };
            *lock(&shared.state) = Some(*s);
            shared.started.store(true, Ordering::SeqCst);
            let cmd = command(s, &c, seq, pid);
            seq += 1;
            cmd
        },
    );
    shared.stop.store(true, Ordering::SeqCst);
    let joined = ui.join();
    // Whatever happened to the UI thread, the terminal is back.
    terminal::restore();
    let report = answered?;
    if joined.is_err() {
        return Err(RuntimeError::Thread {
            name: "display",
            source: std::io::Error::other("it panicked"),
        }
        .into());
    }
    if let Some(e) = lock(&shared.ui_error).take() {
        return Err(tty(e).into());
    }
    if let Some(s) = *lock(&shared.state) {
        eprintln!(
            "{binary}: {} answers; last state: tick {}, t {:.2} s, y {:+.1} ft, heading {:+.1} deg, ground speed {:.1} ft/s",
            report.answered,
            s.tick,
            s.time_s,
            s.y_ft,
            s.heading_rad.to_degrees(),
            s.ground_speed_fps
        );
    }
    Ok(())
}

/// The fixed part of the display.
#[derive(Debug, Clone)]
struct UiInfo {
    scenario: String,
    aircraft: String,
    mode: &'static str,
    runway_width_ft: f64,
    limits: ControlLimits,
}

/// Stops the run as Ctrl-C would outside raw mode: SIGINT to the terminal's foreground
/// process group when that is this process's group (under the launcher: the launcher, which
/// then stops every process of the run), else to this process alone.
fn interrupt_run() {
    // SAFETY: plain syscalls on integers.
    unsafe {
        let fg = terminal::open_tty()
            .map(|t| libc::tcgetpgrp(t.as_raw_fd()))
            .unwrap_or(-1);
        if fg > 0 && fg == libc::getpgrp() {
            libc::kill(0, libc::SIGINT);
        } else {
            libc::kill(libc::getpid(), libc::SIGINT);
        }
    }
}

/// When the UI thread ends before the answering loop (an error, a panic), it stops the run:
/// a pilot nobody can see or steer must not fly on.
struct EndsTheRun<'a>(&'a Shared);

impl Drop for EndsTheRun<'_> {
    fn drop(&mut self) {
        if !self.0.stop.load(Ordering::SeqCst) {
            // SAFETY: a plain syscall.
            unsafe {
                libc::kill(libc::getpid(), libc::SIGINT);
            }
        }
    }
}

fn ui_thread(shared: &Shared, info: &UiInfo) {
    let _ends = EndsTheRun(shared);
    while !shared.started.load(Ordering::SeqCst) {
        if shared.stop.load(Ordering::SeqCst) {
            return;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    if let Err(e) = ui_loop(shared, info) {
        *lock(&shared.ui_error) = Some(e);
    }
}

fn ui_loop(shared: &Shared, info: &UiInfo) -> std::io::Result<()> {
    let mut screen = terminal::Screen::enter()?;
    let timing = HoldTiming::default();
    lock(&shared.model).set_release_events(screen.release_events);
    let mut next_frame = Instant::now();
    let mut rate_mark: Option<(Instant, f64)> = None;
    let mut sim_per_wall = None;
    let mut stopping = false;
    let mut lock_presses_seen = 0u32;
    while !shared.stop.load(Ordering::SeqCst) {
        let wait = next_frame.saturating_duration_since(Instant::now());
        if event::poll(wait)? {
            match event::read()? {
                Event::Key(k) => {
                    let phase = match k.kind {
                        KeyEventKind::Press => KeyPhase::Press,
                        KeyEventKind::Repeat => KeyPhase::Repeat,
                        KeyEventKind::Release => KeyPhase::Release,
                    };
                    match key_meaning(&k) {
                        Some(KeyMeaning::Control(a)) => {
                            lock(&shared.model).key(a, phase, shared.now_s());
                        }
                        Some(KeyMeaning::Quit) if phase == KeyPhase::Press && !stopping => {
                            stopping = true;
                            interrupt_run();
                        }
                        _ => {}
                    }
                }
                Event::Resize(..) => queue!(screen.out, ct::Clear(ct::ClearType::All))?,
                _ => {}
            }
        }
        let pad = lock(&shared.pad).clone();
        {
            let mut m = lock(&shared.model);
            m.set_pad(pad.axes);
            while lock_presses_seen < pad.lock_presses {
                m.key(Action::ToggleTailWheelLock, KeyPhase::Press, shared.now_s());
                lock_presses_seen += 1;
            }
        }
        let now = Instant::now();
        if now < next_frame {
            continue;
        }
        next_frame = (next_frame + FRAME).max(now);
        let state = *lock(&shared.state);
        if let Some(s) = &state {
            match rate_mark {
                Some((t0, sim0)) if now.duration_since(t0) >= Duration::from_secs(1) => {
                    sim_per_wall = Some((s.time_s - sim0) / now.duration_since(t0).as_secs_f64());
                    rate_mark = Some((now, s.time_s));
                }
                None => rate_mark = Some((now, s.time_s)),
                _ => {}
            }
        }
        let commanded = {
            let mut m = lock(&shared.model);
            m.advance(shared.now_s());
            m.controls(&info.limits)
        };
        let gamepad = match (&pad.name, &pad.lost) {
            (Some(n), None) => format!("gamepad: {n}"),
            (Some(n), Some(why)) => format!("gamepad: none ({n} lost: {why})"),
            (None, _) => "gamepad: none".to_string(),
        };
        let view = display::View {
            scenario: &info.scenario,
            aircraft: &info.aircraft,
            mode: info.mode,
            runway_width_ft: info.runway_width_ft,
            limits: info.limits,
            state,
            commanded,
            sim_per_wall,
            gamepad,
            release_events: screen.release_events,
            first_hold_s: timing.first_hold_s,
            stopping,
        };
        draw(&mut screen.out, &display::render(&view))?;
    }
    Ok(())
}

/// Writes the frame over the previous one, each line cut to the terminal's width.
fn draw(out: &mut impl Write, lines: &[String]) -> std::io::Result<()> {
    let (cols, rows) = ct::size().unwrap_or((100, 30));
    for (row, line) in lines.iter().enumerate().take(rows as usize) {
        let text: String = line.chars().take(cols as usize).collect();
        queue!(
            out,
            cursor::MoveTo(0, row as u16),
            style::Print(text),
            ct::Clear(ct::ClearType::UntilNewLine)
        )?;
    }
    queue!(out, ct::Clear(ct::ClearType::FromCursorDown))?;
    out.flush()
}

#[cfg(test)]
mod tests {
    use super::*;
    use plant::controls::Controls;

    fn key(code: KeyCode, modifiers: KeyModifiers) -> Option<KeyMeaning> {
        key_meaning(&KeyEvent::new(code, modifiers))
    }

    #[test]
    fn keys_mean_what_the_help_says() {
        let none = KeyModifiers::NONE;
        use KeyMeaning::{Control, Quit};
        assert_eq!(key(KeyCode::Left, none), Some(Control(Action::PedalLeft)));
        assert_eq!(key(KeyCode::Right, none), Some(Control(Action::PedalRight)));
        assert_eq!(key(KeyCode::Up, none), Some(Control(Action::Push)));
        assert_eq!(key(KeyCode::Down, none), Some(Control(Action::Pull)));
        assert_eq!(
            key(KeyCode::Char('A'), KeyModifiers::SHIFT),
            Some(Control(Action::RollLeft))
        );
        assert_eq!(
            key(KeyCode::Char(' '), none),
            Some(Control(Action::BrakeBoth))
        );
        assert_eq!(
            key(KeyCode::Char('l'), none),
            Some(Control(Action::ToggleTailWheelLock))
        );
        for (c, a) in [
            ('+', Action::PowerUp),
            ('=', Action::PowerUp),
            ('-', Action::PowerDown),
            ('r', Action::ToggleReverse),
            ('R', Action::ToggleReverse),
            (']', Action::SpoilerUp),
            ('[', Action::SpoilerDown),
            ('s', Action::ToggleSpoilersArmed),
            ('b', Action::CycleAutobrake),
        ] {
            assert_eq!(key(KeyCode::Char(c), none), Some(Control(a)), "{c}");
        }
        assert_eq!(key(KeyCode::Char('q'), none), Some(Quit));
        assert_eq!(key(KeyCode::Char('c'), KeyModifiers::CONTROL), Some(Quit));
        assert_eq!(key(KeyCode::Char('x'), none), None);
        assert_eq!(
            key(KeyCode::Esc, none),
            None,
            "a lone ESC may be half an arrow"
        );
    }

    #[test]
    fn the_command_carries_the_controls_tick_seq_and_pid() {
        let s = PlantState {
            tick: 42,
            ..PlantState::default()
        };
        let c = Controls {
            rudder_rad: 0.1,
            brake_right: 0.5,
            tail_wheel_locked: true,
            ..Controls::default()
        };
        let cmd = command(&s, &c, 7, 99);
        assert_eq!((cmd.tick, cmd.seq, cmd.pilot_pid), (42, 7, 99));
        assert_eq!((cmd.rudder_rad, cmd.brake_right), (0.1, 0.5));
        assert_eq!(cmd.tail_wheel_locked, 1);
        // The levers the keys set, on the wire: what the plant reads back is what was keyed.
        let mut m = InputModel::default();
        let limits = ControlLimits {
            rudder_max_rad: 0.5,
            aileron_max_rad: 0.3,
            elevator_max_rad: 0.4,
            nose_steer_max_rad: 0.0,
            autobrake_levels: 2,
        };
        m.set_autobrake_levels(limits.autobrake_levels);
        for (i, a) in [
            Action::ToggleReverse,
            Action::PowerUp,
            Action::PowerUp,
            Action::SpoilerUp,
            Action::ToggleSpoilersArmed,
            Action::CycleAutobrake,
            Action::CycleAutobrake,
        ]
        .into_iter()
        .enumerate()
        {
            m.key(a, KeyPhase::Press, i as f64);
        }
        let cmd = command(&s, &m.controls(&limits), 8, 99);
        assert_eq!(cmd.throttle, [0.2; 4]);
        assert_eq!(cmd.reverse, [1; 4]);
        assert_eq!(
            (cmd.spoiler, cmd.spoilers_armed, cmd.autobrake),
            (0.25, 1, 2)
        );
        let back = runtime::sim::command_controls(&cmd).unwrap();
        assert_eq!(back, m.controls(&limits));
    }
}
