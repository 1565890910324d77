//! The Controller's text commands, port 10020 (aibo-ers7.md §2.1, §7), and the menu names that
//! start each server in Tekkotsu 4.0 and 5.x.
//!
//! `!select "<menu item>"` finds an item by its *displayed* name, depth-first, and activates it;
//! for a behaviour switch that toggles it. Tekkotsu 5.04 lists a running behaviour as
//! `#<label>` (`#WalkController`) and a stopped one as its plain label, before and after it first
//! ran (seen on the 5.04 host simulator, aibo-ers7.md §7). Tekkotsu 4.0's source
//! (`Behaviors/Controls/BehaviorSwitchControl.h`) shows the plain label until the behaviour has
//! been created, then `#<behaviour>` while it runs and `-<behaviour>` while stopped (not seen on
//! a robot). `!set section.key=value` sets a config value (`Config::setValue`). Replies are GUI
//! messages this crate does not rely on.

use super::text::{TextLine, check_line_text, with_record};
use super::{Decode, Decoded, Encode};
use crate::error::{DecodeError, EncodeError, excerpt};
use crate::limits::MAX_TEXT_LINE_BYTES;

/// A command line for the Controller.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ControllerCommand {
    /// `!select "<item>"`: activate (toggle) a menu item by its displayed name.
    Select(String),
    /// `!set <key>=<value>`: set a config value, e.g. `vision.rawcam.transport=TCP`.
    Set {
        /// The dotted key, `section.key` (`vision.rawcam.transport`).
        key: String,
        /// The value as text (`TCP`, `1`, `grayscale`).
        value: String,
    },
    /// `!hello`: the robot answers `hello\n<count>\n`.
    Hello,
    /// `!reset`: return the menu to its root.
    Reset,
    /// `!refresh`: redisplay the current menu.
    Refresh,
}

impl ControllerCommand {
    /// `!select` with the given displayed name.
    pub fn select(item: &str) -> Self {
        ControllerCommand::Select(item.to_owned())
    }

    /// `!set key=value`.
    pub fn set(key: &str, value: &str) -> Self {
        ControllerCommand::Set {
            key: key.to_owned(),
            value: value.to_owned(),
        }
    }

    /// Parses one line's text (without its newline), as the robot side reads it.
    pub fn parse(line: &str) -> Result<Self, DecodeError> {
        let line = line.trim();
        let (word, rest) = match line.split_once(char::is_whitespace) {
            Some((w, r)) => (w, r.trim()),
            None => (line, ""),
        };
        match word {
            "!select" => {
                let item = rest
                    .strip_prefix('"')
                    .and_then(|r| r.strip_suffix('"'))
                    .unwrap_or(rest);
                if item.is_empty() {
                    return Err(invalid("menu item", "!select needs a menu item".into()));
                }
                Ok(ControllerCommand::Select(item.to_owned()))
            }
            "!set" => match rest.split_once('=') {
                Some((key, value)) if !key.trim().is_empty() => Ok(ControllerCommand::Set {
                    key: key.trim().to_owned(),
                    value: value.trim().to_owned(),
                }),
                _ => Err(invalid(
                    "setting",
                    format!("!set needs key=value, got {}", excerpt(rest.as_bytes())),
                )),
            },
            "!hello" => Ok(ControllerCommand::Hello),
            "!reset" => Ok(ControllerCommand::Reset),
            "!refresh" => Ok(ControllerCommand::Refresh),
            _ => Err(DecodeError::Unknown {
                record: Self::RECORD,
                field: "command",
                offset: 0,
                value: excerpt(line.as_bytes()),
            }),
        }
    }

    fn line(&self) -> Result<String, EncodeError> {
        Ok(match self {
            ControllerCommand::Select(item) => {
                if item.is_empty() || item.contains('"') {
                    return Err(EncodeError::BadText {
                        what: "menu item",
                        text: item.clone(),
                        reason: "a menu item must be non-empty and free of quotes",
                    });
                }
                format!("!select \"{item}\"")
            }
            ControllerCommand::Set { key, value } => {
                if key.is_empty() || key.contains(['=', ' ', '\t']) {
                    return Err(EncodeError::BadText {
                        what: "config key",
                        text: key.clone(),
                        reason: "a config key must be non-empty, without '=' or spaces",
                    });
                }
                format!("!set {key}={value}")
            }
            ControllerCommand::Hello => "!hello".into(),
            ControllerCommand::Reset => "!reset".into(),
            ControllerCommand::Refresh => "!refresh".into(),
        })
    }
}

fn invalid(field: &'static str, reason: String) -> DecodeError {
    DecodeError::Invalid {
        record: ControllerCommand::RECORD,
        field,
        offset: 0,
        reason,
    }
}

impl Decode for ControllerCommand {
    const RECORD: &'static str = "controller command";
    const MAX_RECORD_BYTES: usize = MAX_TEXT_LINE_BYTES;

    fn decode(bytes: &[u8]) -> Result<Decoded<Self>, DecodeError> {
        match TextLine::decode(bytes).map_err(|e| with_record(e, Self::RECORD))? {
            Decoded::NeedMore { at_least } => Ok(Decoded::NeedMore { at_least }),
            Decoded::Complete { value, consumed } => Ok(Decoded::Complete {
                value: Self::parse(&value.0)?,
                consumed,
            }),
        }
    }
}

impl Encode for ControllerCommand {
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let line = self.line()?;
        check_line_text("controller command", &line)?;
        out.extend_from_slice(line.as_bytes());
        out.push(b'\n');
        Ok(())
    }
}

/// Which Tekkotsu's menu names to use when starting servers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MenuFlavour {
    /// Tekkotsu 4.0 labels ("Walk Remote Control", …), from TK4
    /// `project/StartupBehavior_SetupTekkotsuMon.cc`.
    Tekkotsu4,
    /// Tekkotsu 5.x labels (the class names: "WalkController", …), from TK5
    /// `REGISTER_BEHAVIOR_MENU_OPT`, as seen working on the 5.04 host simulator (§7).
    Tekkotsu5,
    /// Both: the 5.x names first, then the 4.0 ones. Safe because a name that matches no item
    /// does nothing, and each is tried only while the server's port stays closed.
    #[default]
    Any,
}

/// The servers this crate starts through the Controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum ServerKind {
    /// Walk remote control, port 10050.
    Walk,
    /// Head remote control, port 10052.
    Head,
    /// E-stop remote control, port 10053 (started at boot).
    EStop,
    /// World State Serializer, ports 10031/10032.
    WorldState,
    /// Raw camera server, port 10011.
    RawCam,
}

impl ServerKind {
    /// Every server, in a fixed order.
    pub const ALL: [ServerKind; 5] = [
        ServerKind::Walk,
        ServerKind::Head,
        ServerKind::EStop,
        ServerKind::WorldState,
        ServerKind::RawCam,
    ];

    /// A short name for messages (`"walk"`, `"camera"`, …).
    pub fn name(self) -> &'static str {
        match self {
            ServerKind::Walk => "walk",
            ServerKind::Head => "head",
            ServerKind::EStop => "e-stop",
            ServerKind::WorldState => "world state",
            ServerKind::RawCam => "camera",
        }
    }

    /// The plain menu label (the displayed name before the behaviour first starts).
    pub fn menu_label(self, tekkotsu5: bool) -> &'static str {
        match (self, tekkotsu5) {
            (ServerKind::Walk, false) => "Walk Remote Control",
            (ServerKind::Walk, true) => "WalkController",
            (ServerKind::Head, false) => "Head Remote Control",
            (ServerKind::Head, true) => "HeadController",
            (ServerKind::EStop, false) => "EStop Remote Control",
            (ServerKind::EStop, true) => "EStopController",
            (ServerKind::WorldState, _) => "World State Serializer",
            (ServerKind::RawCam, false) => "Raw Cam Server",
            (ServerKind::RawCam, true) => "RawCam",
        }
    }

    /// The behaviour's class name, which Tekkotsu 4.0's menu shows as `#name` (running) or
    /// `-name` (stopped) once the behaviour exists (5.x shows `#<label>` and `<label>`).
    pub fn behavior_name(self, tekkotsu5: bool) -> &'static str {
        match (self, tekkotsu5) {
            (ServerKind::Walk, false) => "WalkControllerBehavior",
            (ServerKind::Walk, true) => "WalkController",
            (ServerKind::Head, false) => "HeadPointControllerBehavior",
            (ServerKind::Head, true) => "HeadController",
            (ServerKind::EStop, false) => "EStopControllerBehavior",
            (ServerKind::EStop, true) => "EStopController",
            (ServerKind::WorldState, _) => "WorldStateSerializerBehavior",
            (ServerKind::RawCam, false) => "RawCamBehavior",
            (ServerKind::RawCam, true) => "RawCam",
        }
    }

    /// The names to try, in order, to *start* this server while its port is closed: the plain
    /// labels (what 5.04 lists for a stopped behaviour, always; 4.0 before its first start),
    /// then Tekkotsu 4.0's stopped name `-<behaviour>` (from its source). Never a running name
    /// `#…`, which would stop it, and no `-<label>` for 5.x, which 5.04 does not list.
    /// Duplicates (the World State Serializer's label is the same in both versions) appear
    /// once, so no item is toggled twice in one round.
    pub fn select_candidates(self, flavour: MenuFlavour) -> Vec<String> {
        let versions: &[bool] = match flavour {
            MenuFlavour::Tekkotsu4 => &[false],
            MenuFlavour::Tekkotsu5 => &[true],
            MenuFlavour::Any => &[true, false],
        };
        let mut names: Vec<String> = Vec::new();
        for &v in versions {
            push_unique(&mut names, self.menu_label(v).to_owned());
        }
        if versions.contains(&false) {
            push_unique(&mut names, format!("-{}", self.behavior_name(false)));
        }
        names
    }
}

fn push_unique(names: &mut Vec<String>, name: String) {
    if !names.contains(&name) {
        names.push(name);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn select_and_set_are_the_documented_lines() {
        assert_eq!(
            ControllerCommand::select("Walk Remote Control")
                .to_bytes()
                .unwrap(),
            b"!select \"Walk Remote Control\"\n"
        );
        assert_eq!(
            ControllerCommand::set("vision.rawcam.transport", "TCP")
                .to_bytes()
                .unwrap(),
            b"!set vision.rawcam.transport=TCP\n"
        );
    }

    #[test]
    fn a_quote_in_a_menu_item_is_refused() {
        assert!(ControllerCommand::select("a\"b").to_bytes().is_err());
    }

    #[test]
    fn candidates_never_include_a_running_name_and_never_repeat() {
        for kind in ServerKind::ALL {
            let names = kind.select_candidates(MenuFlavour::Any);
            assert!(names.iter().all(|n| !n.starts_with('#')));
            let mut sorted = names.clone();
            sorted.sort();
            sorted.dedup();
            assert_eq!(sorted.len(), names.len());
        }
        assert_eq!(
            ServerKind::WorldState.select_candidates(MenuFlavour::Any),
            ["World State Serializer", "-WorldStateSerializerBehavior"]
        );
        assert_eq!(
            ServerKind::Walk.select_candidates(MenuFlavour::Any),
            [
                "WalkController",
                "Walk Remote Control",
                "-WalkControllerBehavior"
            ]
        );
        assert_eq!(
            ServerKind::Walk.select_candidates(MenuFlavour::Tekkotsu5),
            ["WalkController"]
        );
    }
}
