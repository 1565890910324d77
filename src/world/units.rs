//! Degree fields at the edges: RON files write angles as `*_deg`; inside they are radians.
//!
//! Used as `#[serde(rename = "yaw_deg", with = "deg")]` on a `*_rad` field, so that a world file
//! deserialises straight into the simulator's parameter structs.

/// `with = "deg"` for `f64` radian fields written in degrees.
pub mod deg {
    use serde::{Deserialize, Deserializer, Serializer};

    /// Reads degrees, returns radians.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(f64::deserialize(d)?.to_radians())
    }

    /// Writes radians as degrees.
    pub fn serialize<S: Serializer>(rad: &f64, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_f64(rad.to_degrees())
    }
}

/// `with = "deg_pair"` for `(f64, f64)` radian ranges written in degrees.
pub mod deg_pair {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    /// Reads a pair of degrees, returns radians.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<(f64, f64), D::Error> {
        let (a, b) = <(f64, f64)>::deserialize(d)?;
        Ok((a.to_radians(), b.to_radians()))
    }

    /// Writes a pair of radians as degrees.
    pub fn serialize<S: Serializer>(rad: &(f64, f64), s: S) -> Result<S::Ok, S::Error> {
        (rad.0.to_degrees(), rad.1.to_degrees()).serialize(s)
    }
}
