//! Parsing `--zenith sim|dir:PATH|v4l2:/dev/videoN|fake:`.

use std::path::PathBuf;

use super::ZenithError;

/// Which zenith source, as given on the command line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ZenithSpec {
    /// The simulator's renderer.
    Sim,
    /// A folder of recorded frames.
    Dir(PathBuf),
    /// A V4L2 device, e.g. `/dev/video0`.
    V4l2(String),
    /// The lockstep fake robot's zenith view of its live body, asked for over the robot's own
    /// lockstep link (`AiboRobot::zenith_frame`): only with `--backend aibo` against
    /// `fake-aibo --lockstep`. The lockstep port serves one client, so the view cannot come over
    /// a connection of its own; the robot's `--addr` and `--port-offset` say where it is.
    Fake,
}

impl ZenithSpec {
    /// Parses one of `sim`, `dir:PATH`, `v4l2:DEVICE`, `fake:` (`fake` alone too).
    pub fn parse(text: &str) -> Result<Self, ZenithError> {
        let bad = |reason: &str| ZenithError::BadSpec {
            given: text.to_owned(),
            reason: reason.to_owned(),
        };
        if text == "sim" {
            return Ok(ZenithSpec::Sim);
        }
        if let Some(path) = text.strip_prefix("dir:") {
            if path.is_empty() {
                return Err(bad("dir: needs a folder"));
            }
            return Ok(ZenithSpec::Dir(PathBuf::from(path)));
        }
        if text == "fake" || text == "fake:" {
            return Ok(ZenithSpec::Fake);
        }
        if text.starts_with("fake:") {
            return Err(bad(
                "fake: takes nothing after the colon: the view comes over the robot's own lockstep link (--addr, --port-offset)",
            ));
        }
        if let Some(device) = text.strip_prefix("v4l2:") {
            if device.is_empty() {
                return Err(bad("v4l2: needs a device such as /dev/video0"));
            }
            return Ok(ZenithSpec::V4l2(device.to_owned()));
        }
        Err(bad("unknown source"))
    }
}

impl std::str::FromStr for ZenithSpec {
    type Err = ZenithError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::parse(s)
    }
}

impl std::fmt::Display for ZenithSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ZenithSpec::Sim => write!(f, "sim"),
            ZenithSpec::Dir(p) => write!(f, "dir:{}", p.display()),
            ZenithSpec::V4l2(d) => write!(f, "v4l2:{d}"),
            ZenithSpec::Fake => write!(f, "fake:"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_three_forms_parse_and_others_are_refused() {
        assert_eq!(ZenithSpec::parse("sim").unwrap(), ZenithSpec::Sim);
        assert_eq!(
            ZenithSpec::parse("dir:rec/top").unwrap(),
            ZenithSpec::Dir("rec/top".into())
        );
        assert_eq!(
            ZenithSpec::parse("v4l2:/dev/video2").unwrap(),
            ZenithSpec::V4l2("/dev/video2".into())
        );
        let err = ZenithSpec::parse("usb").unwrap_err().to_string();
        assert!(err.contains("expected sim, dir:PATH or v4l2"), "{err}");
        assert!(ZenithSpec::parse("dir:").is_err());
        assert_eq!(ZenithSpec::parse("fake:").unwrap(), ZenithSpec::Fake);
        assert_eq!(ZenithSpec::parse("fake").unwrap(), ZenithSpec::Fake);
        assert_eq!(ZenithSpec::Fake.to_string(), "fake:");
        let err = ZenithSpec::parse("fake:127.0.0.1").unwrap_err().to_string();
        assert!(err.contains("robot's own lockstep link"), "{err}");
    }
}
