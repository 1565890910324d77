//! Episode logs: `trajectory.csv` and `summary.json` (CONVENTIONS.md, "Files and outputs").
