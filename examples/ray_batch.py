"""Dances a music library on a Ray cluster: songs in, a folder of dances and
its summary table out, as ``dance2gltf batch`` makes them on one machine.

    python examples/ray_batch.py INPUT... -o OUTDIR [--address ADDRESS]
        [--style auto|waltz|tango|cha-cha|rumba] [--seed N]
        [--engine choreo|model] [--fps 24|25|30|60] [--format glb|gltf|bvh]
        [--threads N] [--force] [--json] [--quiet]

INPUT is songs, folders (searched with their subfolders) and text files
listing songs or folders one a line, as for ``dance2gltf batch``; the dances
go under OUTDIR mirroring the folders, with ``OUTDIR/summary.csv`` (path,
output, status, style, style_probability, tempo, dance_tempo,
beats_per_bar, metre_confidence, duration, frames, seconds, error). Dances
already there are skipped unless ``--force``, so an interrupted batch
resumes; a song that fails is reported and the rest are danced; the exit
code is 1 when any song failed. The same seed gives the same files, byte for
byte, as ``dance2gltf batch`` (and ``dance2gltf SONG``).

``--address`` is the cluster's, as ``ray.init`` takes it (``auto`` for the
cluster this machine is part of); without it Ray starts a local instance.

How the work is shared:

- This script (the driver) finds the songs and their outputs
  (``dance2gltf.plan_batch``) and holds the output folder
  (``dance2gltf.BatchFolder``: locked against other batches, cleared of
  what killed runs left).
- Each song is one Ray task. The driver sends it the song's bytes; the task
  dances it with ``dance2gltf.synthesize`` in a scratch folder on whichever
  machine Ray picks, and sends back the dance's files (``Dance.render``) and
  its summary row. The driver writes each dance into the output folder as it
  comes back, all or nothing. The workers need none of the driver's files,
  so no shared file system is needed.
- A task holds ``--threads`` CPUs (default 1) and the module's own threads
  in each worker are limited to as many, so each machine dances as many
  songs at once as it has CPUs without running more threads than it has
  cores. The module releases the GIL while it works.
- At most two songs per CPU of the cluster are in flight at once, so a
  library of any size fits in the driver's memory and Ray's object store.

Every node needs the same Python with ``ray`` (the version the driver has)
and the ``dance2gltf`` wheel (``maturin build --release``) installed.
"""

import argparse
import json
import os
import sys
import tempfile
import time

import ray

import dance2gltf


def main(argv=None):
    args = parse_args(argv)
    try:
        return run(args)
    except (OSError, ValueError) as e:
        # A batch that cannot start: one line, as the command line says it.
        print(f"ray_batch: error: {e}", file=sys.stderr)
        return 1


def parse_args(argv):
    parser = argparse.ArgumentParser(
        prog="ray_batch.py",
        description="Dance a music library on a Ray cluster, as dance2gltf batch does on one machine.",
    )
    parser.add_argument("inputs", nargs="+", metavar="INPUT", help="songs, folders and lists of songs")
    parser.add_argument("-o", "--out", required=True, metavar="OUTDIR", help="the output folder")
    parser.add_argument("--address", help="the Ray cluster's address (default: a local Ray instance)")
    parser.add_argument("--style", default="auto", choices=["auto", *dance2gltf.STYLES])
    parser.add_argument("--seed", type=int, default=0, help="the same seed gives the same files")
    parser.add_argument("--engine", default="choreo", choices=dance2gltf.ENGINES)
    parser.add_argument("--fps", type=int, default=25, choices=dance2gltf.FRAME_RATES)
    parser.add_argument("--format", default="glb", choices=["glb", "gltf", "bvh"])
    parser.add_argument("--threads", type=int, default=1, help="CPUs (and threads) a song's task holds")
    parser.add_argument("-f", "--force", action="store_true", help="dance songs whose output exists again")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON on stdout")
    parser.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")
    args = parser.parse_args(argv)
    if not 0 <= args.seed < 2**64:
        parser.error("--seed must be from 0 to 2**64 - 1")
    if args.threads < 1:
        parser.error("--threads must be at least 1")
    return args


def run(args):
    """Dances the batch; returns the exit code."""
    jobs = dance2gltf.plan_batch(args.inputs, args.out, args.format)
    with dance2gltf.BatchFolder(args.out) as folder:
        folder.clear_leftovers([job["output"] for job in jobs])
        rows = [None] * len(jobs)
        todo = []
        for i, job in enumerate(jobs):
            if job["conflict"]:
                rows[i] = failed(job, job["conflict"], 0.0)
            elif job["done"] and not args.force:
                rows[i] = {"path": job["song"], "output": job["output"], "status": "skipped"}
            else:
                todo.append(i)
        started = time.perf_counter()
        if todo:
            dance_on_ray(args, folder, jobs, todo, rows)
        seconds = time.perf_counter() - started
        summary_path = folder.write_summary(rows)
    return report(args, rows, summary_path, seconds)


def dance_on_ray(args, folder, jobs, todo, rows):
    """Dances the jobs numbered ``todo`` as Ray tasks, writing each dance
    into ``folder`` and its row into ``rows`` as it comes back."""
    # The module's threads (its rayon pool) in every worker of this job.
    threads = {"env_vars": {"RAYON_NUM_THREADS": str(args.threads)}}
    local = {} if args.address else {"include_dashboard": False}
    ray.init(address=args.address, runtime_env=threads, logging_level="warning",
             log_to_driver=False, **local)
    try:
        options = {"style": args.style, "seed": args.seed, "fps": args.fps, "engine": args.engine}
        task = dance_song.options(num_cpus=args.threads)
        in_flight = max(2, 2 * int(ray.cluster_resources().get("CPU", 1)) // args.threads)
        waiting = iter(todo)
        pending = {}
        finished = 0
        while True:
            while len(pending) < in_flight and (i := next(waiting, None)) is not None:
                job = jobs[i]
                try:
                    with open(job["song"], "rb") as f:
                        song = f.read()
                except OSError as e:
                    rows[i] = failed(job, unreadable(job["song"], e), 0.0)
                    finished += 1
                    progress(args, finished, len(todo), rows[i])
                    continue
                name = os.path.basename(job["song"])
                pending[task.remote(song, name, job["song"], job["output"], options)] = i
            if not pending:
                break
            (ref,), _ = ray.wait(list(pending), num_returns=1)
            i = pending.pop(ref)
            rows[i] = collect(folder, jobs[i], ref)
            finished += 1
            progress(args, finished, len(todo), rows[i])
    finally:
        ray.shutdown()


@ray.remote
def dance_song(song, name, shown, output, options):
    """A Ray task: dances a song (its bytes, and its file name, which the
    dance records) and returns the dance's files for ``output`` (a list of
    (path, bytes)) and its summary row, or no files and the row of its
    failure. ``shown`` is the song's path on the driver, for the messages."""
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="dance2gltf-ray-") as scratch:
        path = os.path.join(scratch, name)
        with open(path, "wb") as f:
            f.write(song)
        try:
            dance = dance2gltf.synthesize(path, **options)
            files = dance.render(output)
        except Exception as e:  # a failing song is a row, not the end of the batch
            return [], {"status": "failed", "error": str(e).replace(path, shown),
                        "seconds": time.perf_counter() - started}
    row = {
        "status": "done",
        "style": dance.style,
        "style_probability": next((p for s, p in dance.style_guesses if s == dance.style), None),
        "tempo": dance.tempo,
        "dance_tempo": dance.dance_tempo,
        "beats_per_bar": dance.beats_per_bar,
        "metre_confidence": dance.metre_confidence,
        "duration": dance.duration,
        "frames": dance.frames,
        "seconds": time.perf_counter() - started,
    }
    return files, row


def collect(folder, job, ref):
    """The row of a task that ended, its dance written into ``folder``."""
    try:
        files, row = ray.get(ref)
    except ray.exceptions.RayError as e:
        # The task itself failed: its worker or machine was lost.
        return failed(job, f"{job['song']}: the Ray task failed: {e}", 0.0)
    row = {"path": job["song"], "output": job["output"], **row}
    if row["status"] == "done":
        try:
            folder.write(files)
        except OSError as e:
            return failed(job, str(e), row["seconds"])
    return row


def hundredths(value):
    """A float rounded as the summary table rounds it; anything else as it is."""
    return round(value, 2) if isinstance(value, float) else value


def failed(job, error, seconds):
    return {"path": job["song"], "output": job["output"], "status": "failed",
            "error": error, "seconds": seconds}


def unreadable(song, e):
    """What the command line says of a song it cannot read."""
    if isinstance(e, FileNotFoundError):
        return f"{song}: no such file"
    return f"{song}: cannot read: {e.strerror or e}"


def progress(args, finished, total, row):
    if args.quiet:
        return
    if row["status"] == "failed":
        print(f"ray_batch: failed: {row['error']}", file=sys.stderr)
    else:
        print(f"[{finished}/{total}] {row['path']}: {row['seconds']:.2f} s", file=sys.stderr)


def report(args, rows, summary_path, seconds):
    """Prints the summary as ``dance2gltf batch`` does; returns the exit
    code."""
    count = {status: sum(r["status"] == status for r in rows) for status in ("done", "skipped", "failed")}
    if args.json:
        songs = [{column: hundredths(row.get(column)) for column in dance2gltf.SUMMARY_COLUMNS}
                 for row in rows]
        print(json.dumps({
            "out": args.out, "summary": str(summary_path), "danced": count["done"],
            "skipped": count["skipped"], "failed": count["failed"], "seconds": seconds,
            "songs": songs,
        }, indent=2))
    elif not args.quiet:
        rate = f" ({count['done'] * 60 / seconds:.1f} songs a minute)" if count["done"] else ""
        print(f"danced {count['done']} songs, skipped {count['skipped']} (already there), "
              f"failed {count['failed']}, in {seconds:.1f} s{rate}")
        print(f"summary: {summary_path}")
    if count["failed"]:
        print(f"ray_batch: error: {count['failed']} of {len(rows)} songs failed (see {summary_path})",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
