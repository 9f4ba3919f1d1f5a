//! The songs of a batch danced a few at once, each written all or nothing,
//! a failing song recorded with why and the rest danced.
//!
//! [`run`] starts `workers` tasks on the current rayon pool, each taking
//! the next song in order until none is left, so `workers` songs are danced
//! at once and the songs start in the batch's order. A song's own parallel
//! work (its analysis and retargeting) runs on the same pool, so a pool of
//! `workers` threads keeps the whole batch to that many threads, but for
//! the threads a song starts of its own for a moment: two while the model
//! dances and two while an MP3 decodes, the song's task waiting on them
//! meanwhile.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use crate::character::Character;
use crate::export;
use crate::pipeline::{Options, Session};

use super::{Job, Row};

/// Dances `jobs` with `session`'s dancers, `workers` at once on the
/// current rayon pool, on our mannequin or on `character`, calling
/// `finished` with each song's row as it ends (from the worker that danced
/// it). Returns the rows in the jobs' order.
pub fn run(
    jobs: &[Job],
    session: &Session,
    options: &Options,
    character: Option<&Character>,
    workers: usize,
    finished: &(dyn Fn(&Row) + Sync),
) -> Vec<Row> {
    let rows: Vec<OnceLock<Row>> = jobs.iter().map(|_| OnceLock::new()).collect();
    let next = AtomicUsize::new(0);
    rayon::scope(|scope| {
        for _ in 0..workers.clamp(1, jobs.len().max(1)) {
            scope.spawn(|_| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(job) = jobs.get(i) else { break };
                    let row = dance_job(session, job, options, character);
                    finished(&row);
                    let _ = rows[i].set(row);
                }
            });
        }
    });
    rows.into_iter()
        .zip(jobs)
        .map(|(row, job)| {
            row.into_inner()
                .unwrap_or_else(|| Row::failed(job, "not danced".into(), 0.0))
        })
        .collect()
}

/// Dances one job, on our mannequin or on `character`, and writes its
/// output (making its folder), all or nothing: the song's row, failed with the reason when any step fails or
/// the song shares its output with another. A panic is caught and recorded
/// as the song's failure, so one song cannot end the batch.
pub fn dance_job(
    session: &Session,
    job: &Job,
    options: &Options,
    character: Option<&Character>,
) -> Row {
    let start = Instant::now();
    if let Some(conflict) = job.conflict() {
        return Row::failed(job, conflict, 0.0);
    }
    let work = || -> Result<Row, String> {
        let dance = session
            .dance(&job.song, options, &mut |_| {})
            .map_err(|e| e.to_string())?;
        if let Some(folder) = job.out.parent() {
            std::fs::create_dir_all(folder)
                .map_err(|e| format!("cannot make folder {}: {e}", folder.display()))?;
        }
        let mut files = match character {
            Some(c) => dance.render_on(c, &job.out),
            None => dance.render(&job.out),
        }
        .map_err(|e| e.to_string())?;
        // A loop's music beside it.
        if let Some(path) = crate::pipeline::loop_music_path(&job.out) {
            files.extend(dance.loop_music(&path).map_err(|e| e.to_string())?);
        }
        export::write_files(&files).map_err(|e| e.to_string())?;
        Ok(Row::done(job, &dance, start.elapsed().as_secs_f64()))
    };
    let outcome = catch_unwind(AssertUnwindSafe(work)).unwrap_or_else(|panic| {
        let why = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown cause".into());
        Err(format!("{}: dance2gltf failed: {why}", job.song.display()))
    });
    outcome.unwrap_or_else(|error| Row::failed(job, error, start.elapsed().as_secs_f64()))
}
