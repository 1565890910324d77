//! The simulated ERS-7: rapier physics, a Tekkotsu-like walk, the head and the sensors.
