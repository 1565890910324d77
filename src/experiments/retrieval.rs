//! Tables 4.6–4.8: image retrieval with Bag-of-Visual-Words histograms, judged by ground truth.
//!
//! A database of 200 views at poses spread over the free space reachable from the start and 25
//! query views drawn independently (each at least 0.10 m or 10° from every database pose; the
//! experiment seed's `retrieval_database` and `retrieval_queries` streams); for dictionaries of
//! 25, 50, 100 and 200 words (`--quick`: 25 and 50), built from the dictionary world's views
//! (`--world-dictionary`, default the same world; the dictionary seed, default 0), each query's
//! four most similar database views by cosine similarity of their histograms. An output is
//! successful when its camera lies within 0.30 m and 30° (optical axes' yaw) of the query's.
//! k-th column: of the queries with at least k successful views in the database (answerable at
//! k), those whose first k outputs are all successful. Thesis Table 4.6 (real Aibo, its own
//! database): first output 18 / 23 / 23 / 25 of 25 at 25 / 50 / 100 / 200 words.
//!
//! The dictionaries come from the cache (`experiments::dictionary`), read back from their files.

use std::time::Instant;

use nalgebra::Isometry3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};

use crate::bovw::{StateEncoder, cosine_similarity, most_similar, stream_id};
use crate::robot::GrayFrame;
use crate::vision::{Features, Surf, SurfParams};
use crate::world::World;

use super::dictionary::{DictionaryBuild, cached_dictionaries};
use super::views::{FreeSpace, PlanarPose, ViewRenderer, camera_at, camera_offset};
use super::{
    ExperimentError, ExperimentOptions, ExperimentReport, load_world, progress_bar_with_unit,
    round_to, table,
};

/// Database views.
pub const DATABASE_VIEWS: usize = 200;
/// Query views.
pub const QUERY_VIEWS: usize = 25;
/// Outputs per query.
pub const TOP: usize = 4;
/// A successful output's camera lies within this distance of the query's (metres).
pub const MAX_DISTANCE_M: f64 = 0.30;
/// … and within this angle (degrees).
pub const MAX_ANGLE_DEG: f64 = 30.0;
/// A query lies at least this far (metres) …
pub const QUERY_MIN_DISTANCE_M: f64 = 0.10;
/// … or this angle (degrees) from every database pose.
pub const QUERY_MIN_ANGLE_DEG: f64 = 10.0;
/// Rows of the contact sheet.
const SHEET_ROWS: usize = 8;

/// The thesis's Table 4.6: words, then successes of the first 1–4 outputs, of 25 queries.
const THESIS: [(usize, [usize; 4]); 4] = [
    (25, [18, 14, 7, 2]),
    (50, [23, 20, 17, 8]),
    (100, [23, 22, 17, 9]),
    (200, [25, 23, 20, 11]),
];

/// One view: its pose, its camera, its image and features.
struct View {
    pose: PlanarPose,
    camera: Isometry3<f64>,
    image: GrayFrame,
    features: Features,
}

fn pose_json(p: &PlanarPose) -> Value {
    json!({
        "x_m": round_to(p.x_m, 3),
        "y_m": round_to(p.y_m, 3),
        "yaw_deg": round_to(p.yaw_rad.to_degrees(), 1),
    })
}

/// Runs the experiment.
pub fn run(options: &ExperimentOptions) -> Result<ExperimentReport, ExperimentError> {
    let (world, world_dir) = load_world(options)?;
    let dictionary_world_path = options
        .world_dictionary
        .clone()
        .unwrap_or_else(|| options.world.clone());
    let dictionary_world = World::load(&dictionary_world_path)?;
    let words: &[usize] = if options.quick {
        &[25, 50]
    } else {
        &[25, 50, 100, 200]
    };
    let builds: Vec<DictionaryBuild> = words
        .iter()
        .map(|&w| DictionaryBuild {
            words: w,
            seed: options.dictionary_seed,
            ..DictionaryBuild::default()
        })
        .collect();
    let t = Instant::now();
    let dictionaries = cached_dictionaries(
        &dictionary_world,
        &dictionary_world_path,
        &builds,
        progress_bar_with_unit("dictionary", "views"),
    )?;
    let dictionaries_s = t.elapsed().as_secs_f64();

    // Poses: the database, then the queries away from every database pose.
    let free = FreeSpace::new(&world);
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    rng.set_stream(stream_id("retrieval_database"));
    let mut database_poses = Vec::with_capacity(DATABASE_VIEWS);
    for _ in 0..DATABASE_VIEWS {
        database_poses.push(free.sample(&world, &mut rng, |_| true).ok_or_else(|| {
            ExperimentError::Poses {
                what: "database views",
                why: "the world has no free space reachable from the start",
            }
        })?);
    }
    let database_cameras: Vec<Isometry3<f64>> = database_poses
        .iter()
        .map(|p| camera_at(&world, p))
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    rng.set_stream(stream_id("retrieval_queries"));
    let mut query_poses = Vec::with_capacity(QUERY_VIEWS);
    for _ in 0..QUERY_VIEWS {
        let pose = free
            .sample(&world, &mut rng, |p| {
                let c = camera_at(&world, p);
                database_cameras.iter().all(|d| {
                    let (dist, angle) = camera_offset(&c, d);
                    dist >= QUERY_MIN_DISTANCE_M || angle.to_degrees() >= QUERY_MIN_ANGLE_DEG
                })
            })
            .ok_or_else(|| ExperimentError::Poses {
                what: "query views",
                why: "no pose found at least 0.10 m or 10° from every database pose",
            })?;
        query_poses.push(pose);
    }

    // Render and describe every view once.
    let mut renderer = ViewRenderer::new(&world, &world_dir)?;
    let mut surf = Surf::new(SurfParams::default())?;
    let (mut render_s, mut surf_s) = (0.0, 0.0);
    let mut progress = progress_bar_with_unit("retrieval", "views");
    let total = DATABASE_VIEWS + QUERY_VIEWS;
    let mut views = Vec::with_capacity(total);
    for (k, pose) in database_poses.iter().chain(&query_poses).enumerate() {
        let t = Instant::now();
        let image = renderer.render(&world, pose)?;
        render_s += t.elapsed().as_secs_f64();
        let t = Instant::now();
        let features = surf.extract(&image);
        surf_s += t.elapsed().as_secs_f64();
        views.push(View {
            pose: *pose,
            camera: camera_at(&world, pose),
            image,
            features,
        });
        progress(k + 1, total);
    }
    let (database, queries) = views.split_at(DATABASE_VIEWS);

    // Ground truth: which database views answer each query.
    let success: Vec<Vec<bool>> = queries
        .iter()
        .map(|q| {
            database
                .iter()
                .map(|d| {
                    let (dist, angle) = camera_offset(&q.camera, &d.camera);
                    dist <= MAX_DISTANCE_M && angle.to_degrees() <= MAX_ANGLE_DEG
                })
                .collect()
        })
        .collect();
    let answerable_views: Vec<usize> = success
        .iter()
        .map(|s| s.iter().filter(|&&b| b).count())
        .collect();

    let t = Instant::now();
    let mut entries = Vec::new();
    let mut rows = Vec::new();
    let mut sheet = None;
    let mut headline = (Value::Null, Value::Null);
    for (dictionary, path, _) in &dictionaries {
        let w = dictionary.words();
        let mut encoder = StateEncoder::new(dictionary.clone(), SurfParams::default())?;
        let db_h: Vec<Vec<f32>> = database
            .iter()
            .map(|v| encoder.histogram(&v.features))
            .collect();
        let q_h: Vec<Vec<f32>> = queries
            .iter()
            .map(|v| encoder.histogram(&v.features))
            .collect();
        let mut answerable = [0usize; TOP];
        let mut first_k = [0usize; TOP];
        let mut per_query = Vec::new();
        let mut aliasing = Vec::new();
        let mut outputs: Vec<Vec<(usize, f32)>> = Vec::new();
        for (qi, h) in q_h.iter().enumerate() {
            let top = most_similar(h, &db_h, TOP);
            for k in 0..TOP {
                if answerable_views[qi] > k {
                    answerable[k] += 1;
                    if top.iter().take(k + 1).all(|&(i, _)| success[qi][i]) {
                        first_k[k] += 1;
                    }
                }
            }
            let out: Vec<Value> = top
                .iter()
                .map(|&(i, s)| {
                    let (dist, angle) = camera_offset(&queries[qi].camera, &database[i].camera);
                    json!({
                        "view": i,
                        "similarity": round_to(f64::from(s), 3),
                        "successful": success[qi][i],
                        "distance_m": round_to(dist, 3),
                        "angle_deg": round_to(angle.to_degrees(), 1),
                    })
                })
                .collect();
            if answerable_views[qi] > 0 && !success[qi][top[0].0] {
                let (i, s) = top[0];
                aliasing.push(json!({
                    "query": qi,
                    "query_pose": pose_json(&queries[qi].pose),
                    "output": i,
                    "output_pose": pose_json(&database[i].pose),
                    "similarity": round_to(f64::from(s), 3),
                    "best_successful_similarity": round_to(
                        f64::from(
                            (0..DATABASE_VIEWS)
                                .filter(|&j| success[qi][j])
                                .map(|j| cosine_similarity(h, &db_h[j]))
                                .fold(f32::MIN, f32::max),
                        ),
                        3,
                    ),
                }));
            }
            per_query.push(json!({
                "query": qi,
                "pose": pose_json(&queries[qi].pose),
                "features": queries[qi].features.len(),
                "answerable_views": answerable_views[qi],
                "outputs": out,
            }));
            outputs.push(top);
        }
        // Mean similarity over every (query, database view) pair, by the criterion.
        let (mut same, mut n_same, mut diff, mut n_diff) = (0.0f64, 0usize, 0.0f64, 0usize);
        for (qi, h) in q_h.iter().enumerate() {
            for (i, d) in db_h.iter().enumerate() {
                let s = f64::from(cosine_similarity(h, d));
                if success[qi][i] {
                    same += s;
                    n_same += 1;
                } else {
                    diff += s;
                    n_diff += 1;
                }
            }
        }
        let same = round_to(same / n_same.max(1) as f64, 3);
        let diff = round_to(diff / n_diff.max(1) as f64, 3);
        if w == 50 || headline.0.is_null() {
            headline = (json!(same), json!(diff));
        }
        if w == 50 || sheet.is_none() {
            sheet = Some(outputs);
        }
        let thesis = THESIS.iter().find(|t| t.0 == w).map(|t| t.1);
        rows.push(vec![
            w.to_string(),
            (0..TOP)
                .map(|k| format!("{}/{}", first_k[k], answerable[k]))
                .collect::<Vec<_>>()
                .join(" · "),
            thesis
                .map(|t| t.map(|v| v.to_string()).join(" · ") + " (of 25)")
                .unwrap_or_else(|| "–".into()),
            format!("{same:.3}"),
            format!("{diff:.3}"),
            aliasing.len().to_string(),
        ]);
        entries.push(json!({
            "words": w,
            "queries": QUERY_VIEWS,
            "answerable": answerable,
            "first_k_success": first_k,
            "same_place_similarity": same,
            "different_place_similarity": diff,
            "dictionary": {
                "file": path,
                "seed": dictionary.provenance().seed,
                "world": dictionary.provenance().world,
                "images": dictionary.provenance().images,
                "features": dictionary.provenance().features,
                "iterations": dictionary.provenance().iterations,
            },
            "aliasing": aliasing,
            "per_query": per_query,
        }));
    }
    let retrieval_s = t.elapsed().as_secs_f64();

    let mut files = Vec::new();
    if let Some(outputs) = &sheet {
        let png = contact_sheet(queries, database, outputs, &success)?;
        files.push(("retrieval.png".to_string(), png));
    }
    let unanswerable = answerable_views.iter().filter(|&&a| a == 0).count();
    let markdown = format!(
        "Image retrieval ({} database views, {} queries; success: the output's camera within {} m and {}° of the query's; \
         the k-th column counts, of the queries with at least k successful views in the database, those whose first k \
         outputs all succeed; {} queries have none; dictionaries from {}, seed {})\n\n{}",
        DATABASE_VIEWS,
        QUERY_VIEWS,
        MAX_DISTANCE_M,
        MAX_ANGLE_DEG,
        unanswerable,
        dictionary_world.name,
        options.dictionary_seed,
        table(
            &[
                "words",
                "ours: first 1 · 2 · 3 · 4 outputs",
                "thesis Table 4.6",
                "same-place similarity",
                "different-place similarity",
                "first output wrong",
            ],
            &rows,
        )
    );
    let json = json!({
        "dictionaries": entries,
        "same_place_similarity": headline.0,
        "different_place_similarity": headline.1,
        "answerable_views": answerable_views,
        "criterion": {"max_distance_m": MAX_DISTANCE_M, "max_angle_deg": MAX_ANGLE_DEG},
        "query_separation": {"min_distance_m": QUERY_MIN_DISTANCE_M, "min_angle_deg": QUERY_MIN_ANGLE_DEG},
        "world": world.name,
        "dictionary_world": dictionary_world.name,
        "dictionary_seed": options.dictionary_seed,
        "seed": options.seed,
        "thesis": {
            "queries": 25,
            "first_k_success": THESIS.iter().map(|(w, k)| json!({"words": w, "first_k_success": k})).collect::<Vec<_>>(),
            "note": "real Aibo, the thesis's own database and success judged by eye (Table 4.6)",
        },
        "timing": {
            "dictionaries_s": dictionaries_s,
            "render_s": render_s,
            "surf_s": surf_s,
            "retrieval_s": retrieval_s,
        },
    });
    Ok(ExperimentReport {
        markdown,
        json,
        files,
    })
}

/// A 3 × 5 pixel font for similarities: the digits and a point.
fn glyph(c: char) -> [u8; 5] {
    match c {
        '0' => [0b111, 0b101, 0b101, 0b101, 0b111],
        '1' => [0b010, 0b110, 0b010, 0b010, 0b111],
        '2' => [0b111, 0b001, 0b111, 0b100, 0b111],
        '3' => [0b111, 0b001, 0b111, 0b001, 0b111],
        '4' => [0b101, 0b101, 0b111, 0b001, 0b001],
        '5' => [0b111, 0b100, 0b111, 0b001, 0b111],
        '6' => [0b111, 0b100, 0b111, 0b101, 0b111],
        '7' => [0b111, 0b001, 0b010, 0b010, 0b010],
        '8' => [0b111, 0b101, 0b111, 0b101, 0b111],
        '9' => [0b111, 0b101, 0b111, 0b001, 0b111],
        '.' => [0, 0, 0, 0, 0b010],
        '-' => [0, 0, 0b111, 0, 0],
        _ => [0; 5],
    }
}

fn draw_text(img: &mut image::RgbImage, x: u32, y: u32, text: &str, scale: u32, colour: [u8; 3]) {
    for (n, c) in text.chars().enumerate() {
        let g = glyph(c);
        for (row, bits) in g.iter().enumerate() {
            for col in 0..3 {
                if bits >> (2 - col) & 1 == 1 {
                    for dy in 0..scale {
                        for dx in 0..scale {
                            let px = x + (n as u32 * 4 + col) * scale + dx;
                            let py = y + row as u32 * scale + dy;
                            if px < img.width() && py < img.height() {
                                img.put_pixel(px, py, image::Rgb(colour));
                            }
                        }
                    }
                }
            }
        }
    }
}

/// Table 4.7's layout: per row a query and its four outputs, each output framed green when
/// successful and red when not, its similarity below it.
fn contact_sheet(
    queries: &[View],
    database: &[View],
    outputs: &[Vec<(usize, f32)>],
    success: &[Vec<bool>],
) -> Result<Vec<u8>, ExperimentError> {
    let (w, h) = (queries[0].image.width(), queries[0].image.height());
    let (pad, label) = (6u32, 16u32);
    let rows = queries.len().min(SHEET_ROWS) as u32;
    let cols = 1 + TOP as u32;
    let cell_w = w + 2 * pad;
    let cell_h = h + 2 * pad + label;
    let mut img =
        image::RgbImage::from_pixel(cols * cell_w, rows * cell_h, image::Rgb([255, 255, 255]));
    let blit = |img: &mut image::RgbImage,
                frame: &GrayFrame,
                x0: u32,
                y0: u32,
                frame_colour: Option<[u8; 3]>| {
        if let Some(c) = frame_colour {
            for y in y0 - 3..y0 + h + 3 {
                for x in x0 - 3..x0 + w + 3 {
                    img.put_pixel(x, y, image::Rgb(c));
                }
            }
        }
        for y in 0..h {
            for x in 0..w {
                let g = frame.get(x, y);
                img.put_pixel(x0 + x, y0 + y, image::Rgb([g, g, g]));
            }
        }
    };
    for r in 0..rows as usize {
        let y0 = r as u32 * cell_h + pad;
        blit(&mut img, &queries[r].image, pad, y0, None);
        draw_text(&mut img, pad, y0 + h + 4, &format!("{r}"), 2, [0, 0, 0]);
        for (k, &(i, s)) in outputs[r].iter().enumerate() {
            let x0 = (k as u32 + 1) * cell_w + pad;
            let colour = if success[r][i] {
                [0, 170, 0]
            } else {
                [210, 0, 0]
            };
            blit(&mut img, &database[i].image, x0, y0, Some(colour));
            draw_text(&mut img, x0, y0 + h + 5, &format!("{s:.3}"), 2, [0, 0, 0]);
        }
    }
    let mut bytes = Vec::new();
    image::DynamicImage::ImageRgb8(img).write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )?;
    Ok(bytes)
}
