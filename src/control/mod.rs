//! Closed-loop control: forward by the vanishing point, turns by steering, the collision veto
//! and the RL actions (thesis Tables 3.2, 3.4). Filled in by the control issue.
