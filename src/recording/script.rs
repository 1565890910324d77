//! Command scripts for `aibo-nav drive --cmd SCRIPT`, and the player that turns one into
//! per-frame commands.
//!
//! ```text
//!   script := cmd (';' cmd)*
//!   cmd    := 'walk' F ',' S ',' R ['for' D]     normalised forward, strafe, turn in [−1, 1]
//!           | 'head' ['pan=' P] ['tilt=' T] ['nod=' N]   degrees, absolute, any order
//!           | 'wait' D                           keep the current commands for D
//!   D      := number ('s' | 'ms')
//! ```
//!
//! Examples: `walk 1,0,0 for 6s; walk 0,0,0.5 for 1.5s; head pan=30 tilt=-20; wait 500ms`.
//!
//! Durations are rounded to whole camera frames (1/30 s): commands go out between frames. The
//! player sends each command once; while a walk is held for D (or kept by `wait`), the drive
//! loop re-sends it every second ([`super::KEEP_ALIVE_MS`]), as Tekkotsu's walk GUI does, so
//! the walk's 3 s dead-man stop does not fire. `head` sets the joints it names and keeps the others'
//! targets. A `walk` without `for` and a `head` take no time: the next command goes out with them.
//! Head angles must lie within the ERS-7's ranges (pan ±88°, tilt −75…0°, nod −15…45°).
//! Errors name the column (1-based, in characters) where the problem starts.

use std::fmt;

use super::drive::{CommandSource, Commands};
use crate::robot::{
    CAMERA_FPS, HEAD_NOD_RANGE_RAD, HEAD_PAN_RANGE_RAD, HEAD_TILT_RANGE_RAD, HeadCommand,
    Observation, WalkCommand,
};

/// Longest duration a single command may hold (24 h).
const MAX_DURATION_S: f64 = 86_400.0;

/// A script that did not parse, or holds an out-of-range value.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("script column {column}: {message}")]
pub struct ScriptError {
    /// Column (1-based, in characters) where the problem starts.
    pub column: usize,
    /// What is wrong.
    pub message: String,
}

/// One command of a script.
#[derive(Debug, Clone, PartialEq)]
pub enum ScriptCommand {
    /// Send this walk command, then hold it for `frames` camera frames.
    Walk {
        /// The command (normalised values).
        command: WalkCommand,
        /// Frames to hold it (0: the next command goes out in the same frame).
        frames: u32,
    },
    /// Set the named head joints' targets (degrees); `None` keeps a joint's target.
    Head {
        /// Pan target (degrees, > 0 left).
        pan_deg: Option<f64>,
        /// Tilt target (degrees, ≤ 0 down).
        tilt_deg: Option<f64>,
        /// Nod target (degrees, > 0 up).
        nod_deg: Option<f64>,
    },
    /// Keep the current commands for `frames` camera frames.
    Wait {
        /// Frames to wait.
        frames: u32,
    },
}

/// A parsed script.
#[derive(Debug, Clone, PartialEq)]
pub struct Script {
    commands: Vec<ScriptCommand>,
}

impl Script {
    /// Parses a script (grammar in the module documentation).
    pub fn parse(text: &str) -> Result<Script, ScriptError> {
        let tokens = tokenize(text)?;
        let mut p = Parser {
            tokens,
            pos: 0,
            end_column: text.chars().count() + 1,
        };
        let mut commands = vec![p.command()?];
        while !p.at_end() {
            p.expect_symbol(';')?;
            commands.push(p.command()?);
        }
        Ok(Script { commands })
    }

    /// The commands in order.
    pub fn commands(&self) -> &[ScriptCommand] {
        &self.commands
    }

    /// Total frames the script takes.
    pub fn frames(&self) -> u64 {
        self.commands
            .iter()
            .map(|c| match c {
                ScriptCommand::Walk { frames, .. } | ScriptCommand::Wait { frames } => {
                    *frames as u64
                }
                ScriptCommand::Head { .. } => 0,
            })
            .sum()
    }

    /// A player that sends this script's commands frame by frame.
    pub fn player(&self) -> ScriptPlayer<'_> {
        ScriptPlayer {
            script: self,
            next: 0,
            hold_frames: 0,
            head_deg: (0.0, 0.0, 0.0),
        }
    }
}

/// Plays a [`Script`] as a [`CommandSource`]: the episode ends when the script does.
#[derive(Debug, Clone)]
pub struct ScriptPlayer<'a> {
    script: &'a Script,
    /// Index of the next command to start.
    next: usize,
    /// Frames left in the current hold.
    hold_frames: u32,
    /// Current head targets (pan, tilt, nod) in degrees.
    head_deg: (f64, f64, f64),
}

impl CommandSource for ScriptPlayer<'_> {
    fn next_commands(&mut self, _observation: &Observation) -> Option<Commands> {
        let mut out = Commands::default();
        loop {
            if self.hold_frames > 0 {
                self.hold_frames -= 1;
                return Some(out);
            }
            let command = self.script.commands.get(self.next)?;
            self.next += 1;
            match *command {
                ScriptCommand::Walk { command, frames } => {
                    out.walk = Some(command);
                    self.hold_frames = frames;
                }
                ScriptCommand::Head {
                    pan_deg,
                    tilt_deg,
                    nod_deg,
                } => {
                    let (p, t, n) = self.head_deg;
                    self.head_deg = (
                        pan_deg.unwrap_or(p),
                        tilt_deg.unwrap_or(t),
                        nod_deg.unwrap_or(n),
                    );
                    let (p, t, n) = self.head_deg;
                    out.head = Some(HeadCommand::from_angles_rad(
                        t.to_radians() as f32,
                        p.to_radians() as f32,
                        n.to_radians() as f32,
                    ));
                }
                ScriptCommand::Wait { frames } => self.hold_frames = frames,
            }
        }
    }
}

impl fmt::Display for Script {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, c) in self.commands.iter().enumerate() {
            if i > 0 {
                f.write_str("; ")?;
            }
            match c {
                ScriptCommand::Walk { command, frames } => {
                    write!(
                        f,
                        "walk {},{},{}",
                        command.forward, command.strafe, command.turn
                    )?;
                    if *frames > 0 {
                        write!(f, " for {}ms", frames_to_ms(*frames))?;
                    }
                }
                ScriptCommand::Head {
                    pan_deg,
                    tilt_deg,
                    nod_deg,
                } => {
                    f.write_str("head")?;
                    for (name, v) in [("pan", pan_deg), ("tilt", tilt_deg), ("nod", nod_deg)] {
                        if let Some(v) = v {
                            write!(f, " {name}={v}")?;
                        }
                    }
                }
                ScriptCommand::Wait { frames } => write!(f, "wait {}ms", frames_to_ms(*frames))?,
            }
        }
        Ok(())
    }
}

fn frames_to_ms(frames: u32) -> u64 {
    (frames as u64 * 1000).div_ceil(CAMERA_FPS as u64)
}

// --- tokens and parser ----------------------------------------------------------------------

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Word(String),
    Number(String),
    Symbol(char),
}

#[derive(Debug, Clone)]
struct Token {
    tok: Tok,
    column: usize,
}

fn tokenize(text: &str) -> Result<Vec<Token>, ScriptError> {
    let chars: Vec<char> = text.chars().collect();
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let column = i + 1;
        if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_alphabetic() {
            let start = i;
            while i < chars.len() && chars[i].is_ascii_alphabetic() {
                i += 1;
            }
            tokens.push(Token {
                tok: Tok::Word(chars[start..i].iter().collect::<String>().to_lowercase()),
                column,
            });
        } else if c.is_ascii_digit() || c == '.' || c == '-' || c == '+' {
            let start = i;
            i += 1;
            while i < chars.len() {
                let d = chars[i];
                let exponent_sign = (d == '-' || d == '+') && matches!(chars[i - 1], 'e' | 'E');
                let exponent = (d == 'e' || d == 'E')
                    && chars.get(i + 1).is_some_and(|n| {
                        n.is_ascii_digit() || ((*n == '-' || *n == '+') && i + 2 < chars.len())
                    });
                if d.is_ascii_digit() || d == '.' || exponent || exponent_sign {
                    i += 1;
                } else {
                    break;
                }
            }
            tokens.push(Token {
                tok: Tok::Number(chars[start..i].iter().collect()),
                column,
            });
        } else if matches!(c, ';' | ',' | '=') {
            tokens.push(Token {
                tok: Tok::Symbol(c),
                column,
            });
            i += 1;
        } else {
            return Err(ScriptError {
                column,
                message: format!("unexpected character {c:?}"),
            });
        }
    }
    Ok(tokens)
}

struct Parser {
    tokens: Vec<Token>,
    pos: usize,
    end_column: usize,
}

impl Parser {
    fn at_end(&self) -> bool {
        self.pos >= self.tokens.len()
    }

    fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.pos)
    }

    fn column(&self) -> usize {
        self.peek().map_or(self.end_column, |t| t.column)
    }

    fn error<T>(&self, column: usize, message: impl Into<String>) -> Result<T, ScriptError> {
        Err(ScriptError {
            column,
            message: message.into(),
        })
    }

    fn describe(&self) -> String {
        match self.peek() {
            None => "the end of the script".to_string(),
            Some(t) => match &t.tok {
                Tok::Word(w) => format!("{w:?}"),
                Tok::Number(n) => format!("{n:?}"),
                Tok::Symbol(s) => format!("{s:?}"),
            },
        }
    }

    fn expect_symbol(&mut self, s: char) -> Result<(), ScriptError> {
        match self.peek() {
            Some(Token {
                tok: Tok::Symbol(c),
                ..
            }) if *c == s => {
                self.pos += 1;
                Ok(())
            }
            _ => self.error(
                self.column(),
                format!("expected {s:?}, found {}", self.describe()),
            ),
        }
    }

    fn command(&mut self) -> Result<ScriptCommand, ScriptError> {
        let column = self.column();
        let word = match self.peek() {
            Some(Token {
                tok: Tok::Word(w), ..
            }) => w.clone(),
            _ => {
                return self.error(
                    column,
                    format!(
                        "expected a command (walk, head, wait), found {}",
                        self.describe()
                    ),
                );
            }
        };
        self.pos += 1;
        match word.as_str() {
            "walk" => self.walk(),
            "head" => self.head(),
            "wait" => Ok(ScriptCommand::Wait {
                frames: self.duration()?,
            }),
            _ => self.error(
                column,
                format!("unknown command {word:?} (expected walk, head or wait)"),
            ),
        }
    }

    fn walk(&mut self) -> Result<ScriptCommand, ScriptError> {
        let forward = self.unit_value("forward")?;
        self.expect_symbol(',')?;
        let strafe = self.unit_value("strafe")?;
        self.expect_symbol(',')?;
        let turn = self.unit_value("turn")?;
        let frames = if self.next_is_word("for") {
            self.pos += 1;
            self.duration()?
        } else {
            0
        };
        Ok(ScriptCommand::Walk {
            command: WalkCommand::new(forward as f32, strafe as f32, turn as f32),
            frames,
        })
    }

    fn head(&mut self) -> Result<ScriptCommand, ScriptError> {
        let (mut pan, mut tilt, mut nod) = (None, None, None);
        while let Some(Token {
            tok: Tok::Word(w),
            column,
        }) = self.peek().cloned()
        {
            let (slot, range) = match w.as_str() {
                "pan" => (&mut pan, HEAD_PAN_RANGE_RAD),
                "tilt" => (&mut tilt, HEAD_TILT_RANGE_RAD),
                "nod" => (&mut nod, HEAD_NOD_RANGE_RAD),
                _ => {
                    return self.error(
                        column,
                        format!("unknown head joint {w:?} (expected pan, tilt or nod)"),
                    );
                }
            };
            if slot.is_some() {
                return self.error(column, format!("{w} is given twice"));
            }
            self.pos += 1;
            self.expect_symbol('=')?;
            let value_column = self.column();
            let v = self.number()?;
            let (lo, hi) = (
                (range.0 as f64).to_degrees().round(),
                (range.1 as f64).to_degrees().round(),
            );
            if !(lo..=hi).contains(&v) {
                return self.error(
                    value_column,
                    format!("{w}={v}° is outside the joint's range {lo}° … {hi}°"),
                );
            }
            *slot = Some(v);
        }
        Ok(ScriptCommand::Head {
            pan_deg: pan,
            tilt_deg: tilt,
            nod_deg: nod,
        })
    }

    fn next_is_word(&self, word: &str) -> bool {
        matches!(self.peek(), Some(Token { tok: Tok::Word(w), .. }) if w == word)
    }

    fn number(&mut self) -> Result<f64, ScriptError> {
        let column = self.column();
        match self.peek() {
            Some(Token {
                tok: Tok::Number(n),
                ..
            }) => {
                let v: f64 = n.parse().map_err(|_| ScriptError {
                    column,
                    message: format!("{n:?} is not a number"),
                })?;
                if !v.is_finite() {
                    return self.error(column, format!("{n:?} is not a finite number"));
                }
                self.pos += 1;
                Ok(v)
            }
            _ => self.error(
                column,
                format!("expected a number, found {}", self.describe()),
            ),
        }
    }

    fn unit_value(&mut self, name: &str) -> Result<f64, ScriptError> {
        let column = self.column();
        let v = self.number()?;
        if !(-1.0..=1.0).contains(&v) {
            return self.error(
                column,
                format!("walk {name} {v} is outside [-1, 1] (values are normalised)"),
            );
        }
        Ok(v)
    }

    /// A duration, in whole camera frames.
    fn duration(&mut self) -> Result<u32, ScriptError> {
        let column = self.column();
        let v = self.number()?;
        let scale = match self.peek() {
            Some(Token {
                tok: Tok::Word(u), ..
            }) if u == "s" => 1.0,
            Some(Token {
                tok: Tok::Word(u), ..
            }) if u == "ms" => 0.001,
            _ => {
                return self.error(
                    self.column(),
                    format!(
                        "expected a unit (s or ms) after the duration, found {}",
                        self.describe()
                    ),
                );
            }
        };
        self.pos += 1;
        let secs = v * scale;
        if !(0.0..=MAX_DURATION_S).contains(&secs) {
            return self.error(
                column,
                format!("duration {secs} s is outside 0 … {MAX_DURATION_S} s"),
            );
        }
        Ok((secs * CAMERA_FPS as f64).round() as u32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> ScriptError {
        Script::parse(text).unwrap_err()
    }

    #[test]
    fn a_full_script_parses() {
        let s = Script::parse("walk 1,0,0 for 6s; walk 0, 0, 0.5 for 1500ms;head pan=30 tilt=-20; wait 0.5s; walk -1,0.25,-1e-1").unwrap();
        assert_eq!(
            s.commands(),
            &[
                ScriptCommand::Walk {
                    command: WalkCommand::new(1.0, 0.0, 0.0),
                    frames: 180
                },
                ScriptCommand::Walk {
                    command: WalkCommand::new(0.0, 0.0, 0.5),
                    frames: 45
                },
                ScriptCommand::Head {
                    pan_deg: Some(30.0),
                    tilt_deg: Some(-20.0),
                    nod_deg: None
                },
                ScriptCommand::Wait { frames: 15 },
                ScriptCommand::Walk {
                    command: WalkCommand::new(-1.0, 0.25, -0.1),
                    frames: 0
                },
            ]
        );
        assert_eq!(s.frames(), 240);
        let again = Script::parse(&s.to_string()).unwrap();
        assert_eq!(again, s);
    }

    #[test]
    fn errors_name_the_column() {
        assert_eq!(err("walk 1,0,2").column, 10);
        assert_eq!(err("walk 1,0").column, 9);
        assert_eq!(err("walk 1,0,0 for 2").column, 17);
        assert_eq!(err("walk 1,0,0; jump").column, 13);
        assert_eq!(err("head pan=100").column, 10);
        assert_eq!(err("head tilt=10").column, 11);
        assert_eq!(err("head pan=1 pan=2").column, 12);
        assert_eq!(err("wait -1s").column, 6);
        assert_eq!(err("walk 1,0,0 # x").column, 12);
        assert_eq!(err("").column, 1);
        assert_eq!(err("walk 1,0,0;").column, 12);
        assert_eq!(err("walk 1..2,0,0").column, 6);
    }

    #[test]
    fn the_player_holds_and_sends_each_command_once() {
        let s = Script::parse("walk 1,0,0 for 2.5s; head pan=10; wait 100ms").unwrap();
        let mut p = s.player();
        let obs = Observation {
            frame: 0,
            timestamp_ms: 0,
            head: Default::default(),
            ir: Default::default(),
            accel_m_per_s2: [0.0; 3],
            image: None,
        };
        let mut walks = Vec::new();
        let mut heads = Vec::new();
        let mut frame = 0;
        while let Some(c) = p.next_commands(&obs) {
            if c.walk.is_some() {
                walks.push(frame);
            }
            if c.head.is_some() {
                heads.push(frame);
            }
            frame += 1;
        }
        assert_eq!(frame, 78);
        // The drive loop re-sends the held walk (tests/control_walk_keepalive.rs).
        assert_eq!(walks, vec![0]);
        assert_eq!(heads, vec![75]);
    }
}
