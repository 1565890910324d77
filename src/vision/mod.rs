//! Vision: SURF, matching, motion vectors, vanishing point and steering angle.
