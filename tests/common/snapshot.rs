//! Image snapshots with a tolerance (STYLE.md, "Tests"): a reference PNG under `snapshots/`,
//! compared by the mean absolute difference over all channels and a budget of pixels whose
//! largest channel difference exceeds a threshold. On failure `NAME-actual.png` and
//! `NAME-diff.png` are written beside the reference. References are (re)written only when
//! `AIBO_NAV_UPDATE_SNAPSHOTS=1`.

use std::path::PathBuf;

use image::{DynamicImage, GenericImageView, GrayImage};

/// The environment variable that regenerates references.
pub const UPDATE_VAR: &str = "AIBO_NAV_UPDATE_SNAPSHOTS";

/// Whether a value of [`UPDATE_VAR`] asks for regeneration: exactly `1`, nothing else (unset,
/// empty, `0`, `true`, ` 1` all leave the references alone).
pub fn update_requested_by(value: Option<&std::ffi::OsStr>) -> bool {
    value.is_some_and(|v| v == "1")
}

/// Whether this run regenerates references (`AIBO_NAV_UPDATE_SNAPSHOTS=1`).
pub fn update_requested() -> bool {
    update_requested_by(std::env::var_os(UPDATE_VAR).as_deref())
}

/// How far a rendering may stray from its reference.
#[derive(Debug, Clone, Copy)]
pub struct Tolerance {
    /// Largest mean absolute difference, in 8-bit levels, over all pixels and channels.
    pub mean_abs_diff: f64,
    /// A pixel is "broken" when its largest channel difference exceeds this (levels).
    pub broken_threshold: u8,
    /// Largest share of broken pixels.
    pub broken_fraction: f64,
}

/// The tolerance of the render snapshots: generous enough for another GPU's texture filtering,
/// tight enough that a moved wall, a wrong texture or a shifted camera fails.
pub const RENDER_TOLERANCE: Tolerance = Tolerance {
    mean_abs_diff: 2.0,
    broken_threshold: 24,
    broken_fraction: 0.02,
};

fn reference_path(name: &str) -> PathBuf {
    super::render::repo()
        .join("snapshots")
        .join(format!("{name}.png"))
}

/// Compares `actual` with `snapshots/NAME.png` (or writes it when asked to).
pub fn assert_snapshot(name: &str, actual: &DynamicImage, tolerance: Tolerance) {
    let path = reference_path(name);
    if update_requested() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        actual.save(&path).unwrap();
        eprintln!("{}: reference written", path.display());
        return;
    }
    let reference = image::open(&path).unwrap_or_else(|e| {
        panic!(
            "{}: no usable reference ({e}); run with {UPDATE_VAR}=1 to create it",
            path.display()
        )
    });
    let side = |suffix: &str| path.with_file_name(format!("{name}-{suffix}.png"));
    if reference.dimensions() != actual.dimensions() || reference.color() != actual.color() {
        actual.save(side("actual")).unwrap();
        panic!(
            "{}: reference is {:?} {:?}, rendering is {:?} {:?}",
            path.display(),
            reference.dimensions(),
            reference.color(),
            actual.dimensions(),
            actual.color()
        );
    }
    let (a, r) = (actual.to_rgb8(), reference.to_rgb8());
    let (w, h) = a.dimensions();
    let mut diff = GrayImage::new(w, h);
    let (mut sum, mut broken) = (0u64, 0usize);
    let channels = actual.color().channel_count() as u64;
    for (x, y, pa) in a.enumerate_pixels() {
        let pr = r.get_pixel(x, y);
        let d: Vec<u8> = (0..3).map(|k| pa[k].abs_diff(pr[k])).collect();
        let worst = *d.iter().max().unwrap();
        sum += if channels == 1 {
            d[0] as u64
        } else {
            d.iter().map(|&v| v as u64).sum()
        };
        if worst > tolerance.broken_threshold {
            broken += 1;
        }
        diff.put_pixel(x, y, image::Luma([worst.saturating_mul(4)]));
    }
    let n = (w * h) as f64;
    let mad = sum as f64 / (n * channels.min(3) as f64);
    let broken_fraction = broken as f64 / n;
    let _ = std::fs::remove_file(side("actual"));
    let _ = std::fs::remove_file(side("diff"));
    if mad > tolerance.mean_abs_diff || broken_fraction > tolerance.broken_fraction {
        actual.save(side("actual")).unwrap();
        diff.save(side("diff")).unwrap();
        panic!(
            "{}: mean abs difference {mad:.2} (allowed {}), {:.2} % of pixels differ by more than \
             {} (allowed {:.2} %); wrote {name}-actual.png and {name}-diff.png beside it",
            path.display(),
            tolerance.mean_abs_diff,
            broken_fraction * 100.0,
            tolerance.broken_threshold,
            tolerance.broken_fraction * 100.0
        );
    }
    eprintln!(
        "{name}: mean abs difference {mad:.3}, {:.3} % of pixels over {}",
        broken_fraction * 100.0,
        tolerance.broken_threshold
    );
}
