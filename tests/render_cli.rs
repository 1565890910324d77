//! Guards the `render` command: negative numbers parse, the robot camera writes a 208×160
//! greyscale PNG and a 16-bit depth PNG in millimetres, the zenith camera a 480×360 colour PNG,
//! and a machine without an adapter gets the clear error; `--json | head -c1` (stdout closed
//! early) is no failure.

use std::process::Command;

fn aibo_nav() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_aibo-nav"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

#[test]
fn render_writes_the_robot_view_and_its_depth_in_millimetres() {
    let dir = tempfile::tempdir().unwrap();
    let (out, depth) = (dir.path().join("robot.png"), dir.path().join("depth.png"));
    let status = aibo_nav()
        .args([
            "render", "--pose", "-1.2,0,0", "--head", "-10,-5,5", "--camera", "robot",
        ])
        .arg("--depth")
        .arg(&depth)
        .arg("--out")
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    let image = image::open(&out).unwrap();
    assert_eq!(image.color(), image::ColorType::L8);
    assert_eq!((image.width(), image.height()), (208, 160));
    let depth = image::open(&depth).unwrap();
    assert_eq!(depth.color(), image::ColorType::L16);
    let mm = depth.to_luma16();
    // Every pixel sees something (walls, floor, lab), between the near plane and the lab's far
    // wall about 5.5 m away.
    assert!(
        mm.pixels().all(|p| (5..6000).contains(&p.0[0])),
        "depth out of range"
    );
    // The bottom row sees the floor a couple of decimetres ahead, nearer than the top row.
    assert!(mm.get_pixel(104, 159).0[0] < mm.get_pixel(104, 0).0[0]);
}

#[test]
fn render_writes_the_zenith_view_in_colour() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("zenith.png");
    let output = aibo_nav()
        .args([
            "render",
            "--pose",
            "-0.5,-0.1,-45",
            "--camera",
            "zenith",
            "--json",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(json["camera"], "zenith");
    assert_eq!(json["pose"]["yaw_deg"], -45.0);
    let image = image::open(&out).unwrap();
    assert_eq!(image.color(), image::ColorType::Rgb8);
    assert_eq!((image.width(), image.height()), (480, 360));
}

#[test]
fn render_refuses_a_head_beyond_its_limits_and_depth_for_the_zenith_camera() {
    let out = std::env::temp_dir().join("aibo-nav-never-written.png");
    for args in [
        vec![
            "render", "--pose", "0,0,0", "--head", "100,0,0", "--camera", "robot",
        ],
        vec![
            "render", "--pose", "0,0,0", "--camera", "zenith", "--depth", "d.png",
        ],
    ] {
        let output = aibo_nav()
            .args(args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(output.status.code(), Some(1));
        assert!(!out.exists());
    }
}

#[test]
fn without_an_adapter_render_says_how_to_get_one() {
    let output = aibo_nav()
        .env("WGPU_BACKEND", "none")
        .args([
            "render",
            "--pose",
            "0,0,0",
            "--camera",
            "robot",
            "--out",
            "never.png",
        ])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("no graphics adapter found; on Debian/Ubuntu install mesa-vulkan-drivers"),
        "{stderr}"
    );
}

#[test]
fn render_json_into_a_closed_pipe_still_succeeds() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = aibo_nav()
        .args([
            "render", "--pose", "0,0,0", "--camera", "zenith", "--json", "--out",
        ])
        .arg(dir.path().join("zenith.png"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Close the reading end before the command prints (it renders first), as `head -c1` would.
    drop(child.stdout.take());
    let output = child.wait_with_output().unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

#[test]
fn a_headless_render_prints_no_windowing_noise() {
    // Mesa's device-selection layer asked Wayland for a default GPU and libwayland printed
    // "error: XDG_RUNTIME_DIR is invalid or not set in the environment." at every render.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("robot.png");
    let o = aibo_nav()
        .args(["render", "--pose", "-1.2,0,0", "--camera", "robot", "--out"])
        .arg(&out)
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("DISPLAY")
        .env_remove("NODEVICE_SELECT")
        .output()
        .unwrap();
    assert!(o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        !stderr.contains("XDG_RUNTIME_DIR") && !stderr.contains("error"),
        "stderr: {stderr}"
    );
}
