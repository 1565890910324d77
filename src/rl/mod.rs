//! Learning the T-maze (thesis §2.6, §3.5, Table 2.3): the Natural Actor-Critic on the
//! Bag-of-Visual-Words state with the zenith tracker's reward.
//!
//! ```text
//!   Env (Gymnasium's contract): reset(seed) → (state, info);  step(action) → Step
//!     backend (EnvBackend: a robot + its zenith source, reset together; sim or aibo)
//!     ├─ ActionRunner (closed loop by vision)  ─▶ the robot walks or turns
//!     ├─ StateEncoder (bovw)                    ─▶ x ∈ R^53
//!     └─ Tracker + reward (zenith camera)       ─▶ r, terminated
//!   Learner (NAC | SARSA(λ) | random | oracle Q) ─▶ action
//!   training: experiments (≤ 100 actions) × runs (≤ 20 experiments), a checkpoint per action
//! ```
//!
//! This module depends on `control`, `bovw`, `tracking`, `reward` and the `Robot` trait, never
//! on `sim` or `render`: a simulated environment gets its backend from above.

mod agents;
mod checkpoint;
mod env;
mod memory;
mod nac;
mod policy;
mod presets;
mod training;

pub use agents::{
    AgentObs, BasisKind, Learner, NacAgent, NacConfig, OracleQ, SarsaLambda, Transition,
};
pub use checkpoint::{
    CHECKPOINT_FILE, CHECKPOINT_VERSION, CheckpointError, Loaded, PREVIOUS_CHECKPOINT_FILE, hex,
};
pub use env::{
    BackendTiming, Env, EnvBackend, EnvConfig, EnvError, EnvTiming, Info, Step, TimeLimit,
};
pub use memory::{MEMORY_LEN, Memory, UNCHANGED_SCALE};
pub use nac::{Nac, NacParams, StepRule, UpdateReason, angle_within};
pub use policy::{
    ACTIONS, Projection, RbfBasis, SoftmaxPolicy, argmax, fisher, softmax, squared_distance,
    uniform_action,
};
pub use presets::{DEFAULT_NOVELTY, PRESETS, THESIS_KERNELS, THESIS_SIGMA, preset};
pub use training::{
    ExperimentResult, LEARNED_STREAK, LEFT_STREAK, LOG_HEADER, LearnerKind, MAX_EXPERIMENTS,
    MAX_ITERATIONS, Progress, RunIdentity, RunOutcome, RunReport, RunState, TrainError,
    TrainOptions, evaluate_episode, holds_a_run, log_row, mode_name, outcome_of, stream, train,
};
