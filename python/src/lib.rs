//! `aibo_nav._core`: the Rust side of the Python package `aibo_nav` (python/aibo_nav), a thin
//! layer over the learning's environment (`aibo_nav::rl::Env` on the simulator).
//!
//! ```text
//!   Python: gymnasium.make("AiboNav/TMaze-v0") ─▶ aibo_nav.env.AiboNavEnv (spaces, numpy)
//!                                                   │ bytes, floats, dicts
//!   Rust:   SimEnv (this file) ─▶ Env<SimBackend> (rl::Env, experiments::learning_env)
//! ```
//!
//! Nothing here touches a graphics device until the first `reset` (so importing the package,
//! making an environment and pickling its constructor for a subprocess are cheap); every call
//! that renders or simulates releases the GIL (`Python::detach`), so environments in threads of
//! one process run side by side. Errors become Python exceptions: an unknown world file
//! `FileNotFoundError`, a bad argument `ValueError`, a step before reset or a failing robot
//! `RuntimeError`; never an abort of the interpreter.

use std::path::{Path, PathBuf};

use pyo3::exceptions::{PyFileNotFoundError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use aibo_nav::control::{Action, LoopMode};
use aibo_nav::experiments::dictionary::{DictionaryBuild, cache_path};
use aibo_nav::experiments::learning_env::{SimBackend, sim_env};
use aibo_nav::experiments::resolve_dictionary;
use aibo_nav::rl::{Env, EnvError, Info};
use aibo_nav::world::{self, ResolvedWorld, WorldError};

fn world_error(e: WorldError) -> PyErr {
    match e {
        WorldError::NotFound { .. } => PyFileNotFoundError::new_err(e.to_string()),
        other => PyValueError::new_err(other.to_string()),
    }
}

fn env_error(e: EnvError) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

fn runtime<E: std::fmt::Display>(what: &str) -> impl FnOnce(E) -> PyErr + '_ {
    move |e| PyRuntimeError::new_err(format!("{what}: {e:#}"))
}

/// The simulated learning environment of one world (see the module docs): `reset(seed,
/// experiment)` and `step(action)` return the state as little-endian f32 bytes and the info as
/// a dict; the camera, IR and zenith views of the last state are read separately.
#[pyclass(module = "aibo_nav._core", name = "SimEnv")]
pub struct SimEnv {
    world_arg: PathBuf,
    resolved: ResolvedWorld,
    dictionary: Option<PathBuf>,
    shipped_dictionaries: Option<PathBuf>,
    mode: LoopMode,
    gamma: f64,
    state_len: usize,
    live: Option<Live>,
    /// Wall-clock seconds of the last `Env::step` (the binding's benchmark; not a result).
    last_step_s: f64,
}

/// What the first reset builds.
struct Live {
    env: Env<SimBackend>,
    dictionary_path: PathBuf,
    adapter: String,
}

impl SimEnv {
    /// Builds the environment on first use (a graphics device, the renderer, the dictionary:
    /// from `dictionary`, else the cache, seeded from `shipped_dictionaries` where that holds
    /// this adapter's file, else built now as the CLI would).
    fn live(&mut self) -> PyResult<&mut Live> {
        if self.live.is_none() {
            let gpu = aibo_nav::render::request_device()
                .map_err(runtime("no graphics device for the simulator"))?;
            let world = &self.resolved.world;
            if self.dictionary.is_none()
                && let Some(dir) = &self.shipped_dictionaries
            {
                seed_cache(world, &self.world_arg, &gpu.info.name, dir)?;
            }
            let (dictionary, dictionary_path) =
                resolve_dictionary(world, &self.world_arg, self.dictionary.as_deref())
                    .map_err(runtime("the visual dictionary"))?;
            if dictionary.words() + 3 != self.state_len {
                return Err(PyValueError::new_err(format!(
                    "{}: {} words, but the environment was made for states of {} values",
                    dictionary_path.display(),
                    dictionary.words(),
                    self.state_len
                )));
            }
            let env = sim_env(
                world,
                &self.resolved.assets,
                dictionary,
                self.mode,
                self.gamma,
                &gpu,
            )
            .map_err(runtime("building the simulated environment"))?;
            self.live = Some(Live {
                env,
                dictionary_path,
                adapter: gpu.info.name.clone(),
            });
        }
        Ok(self.live.as_mut().expect("set above"))
    }
}

/// Copies a shipped dictionary into the cache where the cache lacks this adapter's file for the
/// world and `dir` holds one of that name (the name carries the cache key: world, texture
/// files, build parameters, adapter), so that the CLI and Python read the same file.
fn seed_cache(
    world: &aibo_nav::world::World,
    world_arg: &Path,
    adapter: &str,
    dir: &Path,
) -> PyResult<()> {
    let Ok(target) = cache_path(world, world_arg, &DictionaryBuild::default(), adapter) else {
        return Ok(()); // no cache folder: resolve_dictionary says so
    };
    let Some(name) = target.file_name() else {
        return Ok(());
    };
    let shipped = dir.join(name);
    if target.is_file() || !shipped.is_file() {
        return Ok(());
    }
    if let Some(parent) = target.parent() {
        std::fs::create_dir_all(parent).map_err(runtime(&parent.display().to_string()))?;
    }
    // Through a temporary file and a rename: another process may seed the same entry.
    let tmp = target.with_extension(format!("tmp{}", std::process::id()));
    std::fs::copy(&shipped, &tmp).map_err(runtime(&shipped.display().to_string()))?;
    std::fs::rename(&tmp, &target).map_err(runtime(&target.display().to_string()))
}

fn info_dict<'py>(py: Python<'py>, info: &Info) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let t = &info.track;
    let robot = t.robot.as_ref();
    d.set_item("track_status", t.status.as_str())?;
    d.set_item("robot_x_m", robot.map(|r| r.x_m))?;
    d.set_item("robot_y_m", robot.map(|r| r.y_m))?;
    d.set_item(
        "robot_heading_deg",
        robot.map(|r| r.heading_rad.to_degrees()),
    )?;
    d.set_item("distance_m", t.distance_m)?;
    d.set_item("phi_deg", t.phi_rad.map(f64::to_degrees))?;
    d.set_item("in_workspace", t.in_workspace)?;
    d.set_item("action_outcome", info.outcome.map(|o| o.as_str()))?;
    d.set_item("goal_reached", info.goal_reached)?;
    d.set_item("left_workspace", info.left_workspace)?;
    let truth = info.ground_truth;
    d.set_item("true_x_m", truth.map(|g| g.x_m))?;
    d.set_item("true_y_m", truth.map(|g| g.y_m))?;
    d.set_item("true_yaw_deg", truth.map(|g| g.yaw_rad.to_degrees()))?;
    d.set_item("in_contact", truth.map(|g| g.in_contact))?;
    Ok(d)
}

fn state_bytes<'py>(py: Python<'py>, state: &[f32]) -> Bound<'py, PyBytes> {
    let bytes: Vec<u8> = state.iter().flat_map(|v| v.to_le_bytes()).collect();
    PyBytes::new(py, &bytes)
}

/// (state bytes, info) of a reset.
type ResetOut<'py> = (Bound<'py, PyBytes>, Bound<'py, PyDict>);
/// (state bytes, reward, terminated, truncated, info) of a step.
type StepOut<'py> = (Bound<'py, PyBytes>, f64, bool, bool, Bound<'py, PyDict>);

#[pymethods]
impl SimEnv {
    /// `SimEnv(world, action_mode="closed", dictionary=None, gamma=0.95,
    /// shipped_dictionaries=None)`: `world` a world file or a built-in name (`tmaze`,
    /// `tmaze-mirrored`, `empty`); `action_mode` `closed` (by vision, the learning) or `open`
    /// (tests and smoke runs only); `dictionary` a dictionary file (default: the world's,
    /// cached as the CLI caches it). Reads the world file and nothing else.
    #[new]
    #[pyo3(signature = (world, action_mode = "closed", dictionary = None, gamma = 0.95, shipped_dictionaries = None))]
    fn new(
        world: PathBuf,
        action_mode: &str,
        dictionary: Option<PathBuf>,
        gamma: f64,
        shipped_dictionaries: Option<PathBuf>,
    ) -> PyResult<Self> {
        let mode = match action_mode {
            "closed" => LoopMode::Closed,
            "open" => LoopMode::Open,
            other => {
                return Err(PyValueError::new_err(format!(
                    "action_mode {other:?}: expected \"closed\" (by vision, the learning) or \"open\" (open loop: tests and smoke runs only)"
                )));
            }
        };
        if !(0.0..=1.0).contains(&gamma) {
            return Err(PyValueError::new_err(format!(
                "gamma {gamma}: expected a discount in [0, 1]"
            )));
        }
        let resolved = world::resolve(&world).map_err(world_error)?;
        let words = match &dictionary {
            Some(path) => aibo_nav::bovw::Dictionary::load(path)
                .map_err(|e| PyValueError::new_err(e.to_string()))?
                .words(),
            None => DictionaryBuild::default().words,
        };
        Ok(Self {
            world_arg: world,
            resolved,
            dictionary,
            shipped_dictionaries,
            mode,
            gamma,
            state_len: words + 3,
            live: None,
            last_step_s: 0.0,
        })
    }

    /// Starts experiment `experiment` of the run of `seed` (as `aibo-nav episode --seed` and
    /// `train` number them): (state bytes, info).
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: u64,
        experiment: u32,
    ) -> PyResult<ResetOut<'py>> {
        let (state, info) = py.detach(|| -> PyResult<_> {
            let live = self.live()?;
            live.env.reset(seed, experiment).map_err(env_error)
        })?;
        Ok((state_bytes(py, &state), info_dict(py, &info)?))
    }

    /// Runs action `action` (0 FORWARD, 1 BACKWARD, 2 LEFT, 3 RIGHT): (state bytes, reward,
    /// terminated, truncated, info). `truncated` here is the tracker's (lost three actions in
    /// a row); the time limit is Gymnasium's `TimeLimit`.
    fn step<'py>(&mut self, py: Python<'py>, action: i64) -> PyResult<StepOut<'py>> {
        let a = usize::try_from(action)
            .ok()
            .and_then(Action::from_index)
            .ok_or_else(|| {
                PyValueError::new_err(format!(
                    "action {action}: expected 0 FORWARD, 1 BACKWARD, 2 LEFT or 3 RIGHT"
                ))
            })?;
        let Some(live) = self.live.as_mut() else {
            return Err(PyRuntimeError::new_err(
                "step called before reset: call reset first",
            ));
        };
        let (step, seconds) = py.detach(|| {
            let started = std::time::Instant::now();
            let step = live.env.step(a);
            (step, started.elapsed().as_secs_f64())
        });
        self.last_step_s = seconds;
        let step = step.map_err(env_error)?;
        Ok((
            state_bytes(py, &step.state),
            step.reward,
            step.terminated,
            step.truncated,
            info_dict(py, &step.info)?,
        ))
    }

    /// The robot camera's frame behind the last state (row-major 8-bit grey, `camera_size`),
    /// or None before the first reset.
    fn camera<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyBytes>> {
        let obs = self.live.as_ref()?.env.last_observation()?;
        obs.image.as_ref().map(|f| PyBytes::new(py, f.pixels()))
    }

    /// The IR readings behind the last state (near, far, chest; mm, clamped to each sensor's
    /// range as trajectory.csv writes them), or None before the first reset.
    fn ir_mm(&self) -> Option<(f32, f32, f32)> {
        let obs = self.live.as_ref()?.env.last_observation()?;
        let s = &self.resolved.world.sensors;
        let clamp =
            |v: f32, r: &aibo_nav::world::IrSensor| v.clamp(r.min_mm as f32, r.max_mm as f32);
        Some((
            clamp(obs.ir.near_mm, &s.near),
            clamp(obs.ir.far_mm, &s.far),
            clamp(obs.ir.chest_mm, &s.chest),
        ))
    }

    /// The zenith camera's frame of the last reset or step (row-major RGB, `zenith_size`), or
    /// None before the first reset.
    fn zenith<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyBytes>> {
        let frame = self.live.as_ref()?.env.last_zenith()?;
        Some(PyBytes::new(py, frame.as_raw()))
    }

    /// Frees the renderer and the simulator (a later reset builds them again).
    fn close(&mut self, py: Python<'_>) {
        let live = self.live.take();
        py.detach(move || drop(live));
    }

    /// Wall-clock seconds the last step spent in `rl::Env::step` (for measuring the binding's
    /// own cost, `tools/bench_python_env.py`; not a result).
    #[getter]
    fn last_step_s(&self) -> f64 {
        self.last_step_s
    }

    /// Values in a state (dictionary words + 3).
    #[getter]
    fn state_len(&self) -> usize {
        self.state_len
    }

    /// The world's name.
    #[getter]
    fn world_name(&self) -> String {
        self.resolved.world.name.clone()
    }

    /// SHA-256 of the world file (of a built-in world's text).
    #[getter]
    fn world_sha256(&self) -> String {
        self.resolved.world_ref.sha256.clone()
    }

    /// `closed` or `open`.
    #[getter]
    fn action_mode(&self) -> &'static str {
        aibo_nav::rl::mode_name(self.mode)
    }

    /// The robot camera's (width, height) in pixels.
    #[getter]
    fn camera_size(&self) -> (u32, u32) {
        let c = &self.resolved.world.robot_camera;
        (c.width, c.height)
    }

    /// The zenith camera's (width, height) in pixels.
    #[getter]
    fn zenith_size(&self) -> (u32, u32) {
        let c = &self.resolved.world.zenith_camera;
        (c.width, c.height)
    }

    /// The IR sensors' ranges, [(min_mm, max_mm)] for near, far, chest.
    #[getter]
    fn ir_ranges_mm(&self) -> Vec<(f64, f64)> {
        let s = &self.resolved.world.sensors;
        [&s.near, &s.far, &s.chest]
            .iter()
            .map(|r| (r.min_mm, r.max_mm))
            .collect()
    }

    /// The dictionary file in use (None before the first reset).
    #[getter]
    fn dictionary_path(&self) -> Option<String> {
        self.live
            .as_ref()
            .map(|l| l.dictionary_path.display().to_string())
    }

    /// The graphics adapter rendering (None before the first reset).
    #[getter]
    fn adapter(&self) -> Option<String> {
        self.live.as_ref().map(|l| l.adapter.clone())
    }

    /// Whether the renderer and simulator are built (after a reset, before close).
    #[getter]
    fn is_live(&self) -> bool {
        self.live.is_some()
    }

    fn __repr__(&self) -> String {
        format!(
            "SimEnv(world={:?}, action_mode={:?}, live={})",
            self.resolved.world.name,
            self.action_mode(),
            self.live.is_some()
        )
    }
}

/// The file name the dictionary cache gives the default dictionary of `world` rendered on
/// `adapter` (`dictionary-NAME-50w-KEY.bovw`), for shipping prebuilt dictionaries.
#[pyfunction]
fn dictionary_cache_name(world: PathBuf, adapter: &str) -> PyResult<String> {
    let resolved = world::resolve(&world).map_err(world_error)?;
    let path = cache_path(
        &resolved.world,
        &world,
        &DictionaryBuild::default(),
        adapter,
    )
    .map_err(runtime("the dictionary cache"))?;
    Ok(path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default())
}

/// The `aibo-nav` command line in this process: `cli(["experiment", "learning", ...])` (the
/// program's name is added), with the GIL released; returns the exit status (0 success, 1 an
/// error reported on stderr, 2 a usage error).
#[pyfunction]
fn cli(py: Python<'_>, args: Vec<String>) -> u8 {
    let argv: Vec<String> = std::iter::once("aibo-nav".to_string())
        .chain(args)
        .collect();
    py.detach(|| aibo_nav::cli::main_from(argv))
}

/// The extension module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<SimEnv>()?;
    m.add_function(wrap_pyfunction!(cli, m)?)?;
    m.add_function(wrap_pyfunction!(dictionary_cache_name, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
