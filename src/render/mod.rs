//! Headless wgpu rendering of the robot camera and the zenith camera.
