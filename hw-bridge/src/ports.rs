//! The TCP ports of the TekkotsuMon servers (aibo-ers7.md §2.2) and the fake robot's lockstep
//! port, each configurable, all shifted together by a port offset.

/// Every port the bridge talks to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Ports {
    /// Controller GUI port (default: 10020, `controller.gui_port`).
    pub controller: u16,
    /// E-stop remote control (default: 10053, `main.estopControl_port`).
    pub estop: u16,
    /// Walk remote control (default: 10050, `main.walkControl_port`).
    pub walk: u16,
    /// Head remote control (default: 10052, `main.headControl_port`).
    pub head: u16,
    /// World State Serializer joints/sensors (default: 10031, `main.wsjoints_port`).
    pub world_state: u16,
    /// Raw camera server (default: 10011, `vision.rawcam.port`).
    pub camera: u16,
    /// The fake robot's lockstep extension (default: 10090; not a Tekkotsu port).
    pub lockstep: u16,
}

impl Default for Ports {
    fn default() -> Self {
        Self {
            controller: 10020,
            estop: 10053,
            walk: 10050,
            head: 10052,
            world_state: 10031,
            camera: 10011,
            lockstep: 10090,
        }
    }
}

/// A port offset that pushes a port past 65535.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("port offset {offset} moves the {server} port {port} beyond 65535")]
pub struct PortError {
    /// The offset.
    pub offset: u16,
    /// The server whose port overflows.
    pub server: &'static str,
    /// Its port before the offset.
    pub port: u16,
}

impl Ports {
    /// The ports as `(server name, port)` pairs, in a fixed order.
    pub fn named(&self) -> [(&'static str, u16); 7] {
        [
            ("controller", self.controller),
            ("e-stop", self.estop),
            ("walk", self.walk),
            ("head", self.head),
            ("world state", self.world_state),
            ("camera", self.camera),
            ("lockstep", self.lockstep),
        ]
    }

    /// Every port moved up by `offset` (so several fake robots can share a host).
    pub fn with_offset(self, offset: u16) -> Result<Self, PortError> {
        let shift = |server: &'static str, port: u16| {
            port.checked_add(offset).ok_or(PortError {
                offset,
                server,
                port,
            })
        };
        Ok(Self {
            controller: shift("controller", self.controller)?,
            estop: shift("e-stop", self.estop)?,
            walk: shift("walk", self.walk)?,
            head: shift("head", self.head)?,
            world_state: shift("world state", self.world_state)?,
            camera: shift("camera", self.camera)?,
            lockstep: shift("lockstep", self.lockstep)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_offset_shifts_every_port() {
        let p = Ports::default().with_offset(100).unwrap();
        assert_eq!(p.walk, 10150);
        assert_eq!(p.lockstep, 10190);
        assert!(Ports::default().with_offset(60000).is_err());
    }
}
