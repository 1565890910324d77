//! Experiments of the thesis's chapter 4, in simulation, with ground truth.
