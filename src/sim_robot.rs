//! `SimRobot`: the simulator (and, once attached, the renderer) behind the `Robot` interface.
