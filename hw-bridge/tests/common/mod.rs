//! Shared test fixtures: a kinematic body for the fake robot, scripted TCP servers, short
//! timeouts.
#![allow(dead_code)]

use std::io::Write;
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

use hw_bridge::client::LinkTimeouts;
use hw_bridge::codec::{CameraImage, CameraMessage, Encode, Truth, WorldState};
use hw_bridge::robot_side::{BodyError, BodyFrame, GrayImage, RobotBody};

/// Timeouts short enough for tests on a loaded 2-core machine, long enough not to fire spuriously.
pub fn test_timeouts() -> LinkTimeouts {
    LinkTimeouts {
        connect_timeout: Duration::from_millis(500),
        poll_interval: Duration::from_millis(20),
        write_timeout: Duration::from_secs(1),
        stall_timeout: Duration::from_millis(600),
        frame_timeout: Duration::from_secs(1),
        reply_timeout: Duration::from_secs(5),
        reconnect_deadline: Duration::from_secs(4),
        backoff_initial: Duration::from_millis(10),
        backoff_max: Duration::from_millis(200),
        select_wait: Duration::from_millis(250),
        estop_timeout: Duration::from_secs(2),
        estop_release_wait: hw_bridge::client::ESTOP_FADE_OUT,
    }
}

/// What the kinematic body was asked to do, per step index at which the call came.
#[derive(Debug, Default)]
pub struct BodyLog {
    pub walk_calls: Vec<(u32, [f32; 3])>,
    pub head_calls: Vec<(u32, [f32; 3])>,
}

/// A deterministic stand-in for the simulator in the protocol tests: it integrates the walk
/// command kinematically (0.16 m/s at forward = 1, 2.03 rad/s at turn = 1) and draws a 32×24
/// frame whose pixels encode the frame number. The real simulator is exercised end to end in the
/// main crate's tests.
pub struct KinematicBody {
    steps: u32,
    x_m: f64,
    y_m: f64,
    yaw_rad: f64,
    walk: [f32; 3],
    head: [f32; 3],
    pub log: Arc<Mutex<BodyLog>>,
}

impl KinematicBody {
    pub fn new() -> Self {
        Self {
            steps: 0,
            x_m: 0.0,
            y_m: 0.0,
            yaw_rad: 0.0,
            walk: [0.0; 3],
            head: [0.0; 3],
            log: Arc::new(Mutex::new(BodyLog::default())),
        }
    }
}

/// The pixels of frame `n` in the kinematic body's images.
pub fn frame_pixels(n: u32, width: u32, height: u32) -> Vec<u8> {
    (0..width * height)
        .map(|i| (i.wrapping_mul(7).wrapping_add(n.wrapping_mul(13)) % 256) as u8)
        .collect()
}

impl RobotBody for KinematicBody {
    fn apply_walk(&mut self, walk: [f32; 3]) -> Result<(), BodyError> {
        self.walk = walk;
        self.log.lock().unwrap().walk_calls.push((self.steps, walk));
        Ok(())
    }

    fn apply_head(&mut self, head: [f32; 3]) -> Result<(), BodyError> {
        self.head = head;
        self.log.lock().unwrap().head_calls.push((self.steps, head));
        Ok(())
    }

    fn step(&mut self) -> Result<BodyFrame, BodyError> {
        let frame = self.steps;
        if frame > 0 {
            let dt = 1.0 / 30.0;
            let v = 0.16 * self.walk[0] as f64;
            self.yaw_rad += 2.03 * self.walk[2] as f64 * dt;
            self.x_m += v * self.yaw_rad.cos() * dt;
            self.y_m += v * self.yaw_rad.sin() * dt;
        }
        self.steps += 1;
        let mut ws = WorldState::default();
        ws.outputs[12] = self.head[0];
        ws.outputs[13] = self.head[1];
        ws.outputs[14] = self.head[2];
        ws.sensors[0] = 500.0 - (self.x_m * 100.0) as f32;
        ws.sensors[5] = -9.81;
        Ok(BodyFrame {
            camera_frame: frame,
            timestamp_ms: (frame as u64 * 1000 / 30) as u32,
            image: Some(GrayImage {
                width: 32,
                height: 24,
                pixels: frame_pixels(frame, 32, 24),
            }),
            linear_luminance: true,
            world_state: ws,
            truth: Some(Truth {
                x_m: self.x_m,
                y_m: self.y_m,
                yaw_rad: self.yaw_rad,
                in_contact: false,
                contact_onsets: 0,
            }),
        })
    }
}

/// A camera frame of the kinematic body's pattern, encoded.
pub fn camera_frame_bytes(n: u32) -> Vec<u8> {
    CameraMessage::Image(CameraImage::raw_luminance(
        32,
        24,
        4,
        n * 33,
        n,
        frame_pixels(n, 32, 24),
    ))
    .to_bytes()
    .unwrap()
}

/// One step of a scripted connection.
#[derive(Clone)]
pub enum Act {
    Send(Vec<u8>),
    Sleep(Duration),
    /// Keep the connection open without sending until the server is dropped.
    Hold,
}

/// A TCP server on 127.0.0.1 (ephemeral port) that plays one script per accepted connection,
/// in order, then closes each; connections beyond the scripts are held open silently.
pub struct ScriptedServer {
    pub addr: SocketAddr,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<Vec<Vec<u8>>>>,
}

impl ScriptedServer {
    pub fn start(scripts: Vec<Vec<Act>>) -> Self {
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        listener.set_nonblocking(true).unwrap();
        let addr = listener.local_addr().unwrap();
        let stop = Arc::new(AtomicBool::new(false));
        let thread_stop = stop.clone();
        let thread = std::thread::Builder::new()
            .name("test-scripted-server".into())
            .spawn(move || {
                let mut received = Vec::new();
                let mut scripts = scripts.into_iter();
                let mut held: Vec<TcpStream> = Vec::new();
                while !thread_stop.load(Ordering::Relaxed) {
                    let Ok((mut stream, _)) = listener.accept() else {
                        std::thread::sleep(Duration::from_millis(5));
                        continue;
                    };
                    stream.set_nonblocking(false).unwrap();
                    let Some(script) = scripts.next() else {
                        held.push(stream);
                        continue;
                    };
                    let mut hold = false;
                    for act in script {
                        match act {
                            Act::Send(bytes) => {
                                if stream.write_all(&bytes).is_err() {
                                    break;
                                }
                            }
                            Act::Sleep(d) => std::thread::sleep(d),
                            Act::Hold => hold = true,
                        }
                    }
                    if hold {
                        held.push(stream);
                    } else {
                        received.push(Vec::new());
                    }
                }
                received
            })
            .unwrap();
        Self {
            addr,
            stop,
            thread: Some(thread),
        }
    }
}

impl Drop for ScriptedServer {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
