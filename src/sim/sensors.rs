//! The ERS-7's distance sensors and accelerometer (aibo-ers7.md §1.3, §1.4).
//!
//! Each IR channel measures on its own schedule (head ≈ 50 ms, chest ≈ 40 ms) and repeats its last
//! reading in between. The head's one distance unit alternates between its near and far
//! channels, so the far channel is offset by half a period. A measurement is a ray cast (parry)
//! from the sensor along its beam against the floors and walls, plus Gaussian noise of σ = 2 % of
//! the distance + 2 mm by default (an assumption: no source gives it). The device saturates:
//! readings are clamped to its range, so a nose against a wall reads the minimum and open space
//! reads the maximum.
//!
//! The accelerometer measures specific force (acceleration minus gravity) in the body frame and
//! reports it on Tekkotsu's axes: `BAccel` backward, `LAccel` left, `DAccel` down (so standing
//! still `DAccel ≈ −9.8`, and the walk's nose-down pitch makes `BAccel` positive), clamped to the
//! device's ±2 g.

use nalgebra::Vector3;

use super::noise::NoiseStream;
use crate::world::IrSensor;

/// Standard gravity (m/s²).
pub const GRAVITY_M_PER_S2: f64 = 9.80665;
/// The accelerometer's range: ±2 g (MI7 §3.2.6).
pub const ACCEL_RANGE_M_PER_S2: f64 = 2.0 * GRAVITY_M_PER_S2;
/// Rays are cast this much beyond a sensor's maximum range (saturated readings need no more).
const CAST_MARGIN: f64 = 1.25;

/// One IR distance channel.
#[derive(Debug, Clone)]
pub struct IrChannel {
    params: IrSensor,
    next_due_s: f64,
    reading_mm: f64,
    rng: NoiseStream,
}

impl IrChannel {
    /// A channel whose first scheduled measurement after t = 0 is at `first_due_s` (the
    /// simulator measures every channel once at t = 0).
    pub fn new(params: &IrSensor, seed: u64, stream: &str, first_due_s: f64) -> Self {
        Self {
            params: params.clone(),
            next_due_s: first_due_s,
            reading_mm: params.max_mm,
            rng: NoiseStream::new(seed, stream),
        }
    }

    /// How far to cast the ray (metres).
    pub fn cast_range_m(&self) -> f64 {
        self.params.max_mm * CAST_MARGIN / 1000.0
    }

    /// Whether a measurement is due at `now_s`; if so, the schedule advances past `now_s`.
    pub fn take_due(&mut self, now_s: f64) -> bool {
        if now_s + 1e-9 < self.next_due_s {
            return false;
        }
        // Skip every period that has passed (one normally), keeping the schedule's phase.
        let period = self.params.period_s;
        let missed = libm::floor((now_s + 1e-9 - self.next_due_s) / period) + 1.0;
        self.next_due_s += missed * period;
        true
    }

    /// Records a measurement of the true distance (metres; `None`: nothing within the cast
    /// range).
    pub fn measure(&mut self, true_distance_m: Option<f64>) {
        let d_mm = true_distance_m.map_or(self.cast_range_m() * 1000.0, |d| d * 1000.0);
        let p = &self.params;
        let sigma = p.relative_sigma * d_mm + p.absolute_sigma_mm;
        let noisy = d_mm + self.rng.normal(sigma);
        self.reading_mm = noisy.clamp(p.min_mm, p.max_mm);
    }

    /// The last reading (millimetres), as the world-state record carries it.
    pub fn reading_mm(&self) -> f32 {
        self.reading_mm as f32
    }
}

/// The three-axis accelerometer.
#[derive(Debug, Clone)]
pub struct Accelerometer {
    sigma_m_per_s2: f64,
    rng: NoiseStream,
}

impl Accelerometer {
    /// An accelerometer with white noise of σ `sigma_m_per_s2` on each axis.
    pub fn new(sigma_m_per_s2: f64, seed: u64) -> Self {
        Self {
            sigma_m_per_s2,
            rng: NoiseStream::new(seed, "accel"),
        }
    }

    /// A reading from the specific force in the body frame (x forward, y left, z up; m/s²),
    /// on Tekkotsu's axes [BAccel, LAccel, DAccel].
    pub fn measure(&mut self, specific_force_body: Vector3<f64>) -> [f32; 3] {
        let f = specific_force_body;
        let axes = [-f.x, f.y, -f.z];
        axes.map(|a| {
            (a + self.rng.normal(self.sigma_m_per_s2))
                .clamp(-ACCEL_RANGE_M_PER_S2, ACCEL_RANGE_M_PER_S2) as f32
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::SensorParams;

    #[test]
    fn readings_saturate_at_the_range() {
        let p = SensorParams::default().near;
        let mut ch = IrChannel::new(&p, 0, "near", 0.05);
        ch.measure(Some(0.01));
        assert_eq!(ch.reading_mm(), 50.0);
        ch.measure(None);
        assert_eq!(ch.reading_mm(), 500.0);
        ch.measure(Some(3.0));
        assert_eq!(ch.reading_mm(), 500.0);
    }

    #[test]
    fn the_schedule_repeats_every_period() {
        let p = SensorParams::default().chest;
        let mut ch = IrChannel::new(&p, 0, "chest", p.period_s);
        let dt = 1.0 / 240.0;
        let due: Vec<usize> = (1..=60).filter(|&k| ch.take_due(k as f64 * dt)).collect();
        // 0.04 s period over 0.25 s: due at about 0.04, 0.08, …, 0.24.
        assert_eq!(due.len(), 6, "{due:?}");
    }

    #[test]
    fn standing_level_reads_minus_one_g_down() {
        let mut a = Accelerometer::new(0.0, 0);
        let r = a.measure(Vector3::new(0.0, 0.0, GRAVITY_M_PER_S2));
        assert_eq!(r, [0.0, 0.0, -GRAVITY_M_PER_S2 as f32]);
    }
}
