"""What every run of a scene shares, TDGL or hydrodynamics: its description, its folder, resuming, its end."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import signal
import sys
from collections.abc import Callable, Iterable
from pathlib import Path

from . import provenance
from .errors import BlowUp
from .files import json_safe, mark_failed, write_failure

RUNS = Path("runs")
FINISHED = ("finished-steady", "decayed", "tau-end")


class ResumeError(ValueError):
    """A run directory that cannot be resumed with the given scene; the message names the difference."""


def description(scene: object) -> dict:
    """The resolved run description (run.json "scene"): every validated value, none of the file's text."""
    d = dataclasses.asdict(scene)
    d.pop("path")
    d.pop("overrides")
    return json_safe(d)


def default_directory(scene: object) -> Path:
    """runs/<scene>/<10 hex digits of the resolved description's sha256>: one folder per configuration."""
    key = hashlib.sha256(json.dumps(description(scene), sort_keys=True).encode()).hexdigest()[:10]
    return RUNS / scene.name / key


def point_latest(path: Path) -> None:
    """runs/<scene>/latest -> the newest run directory of that scene (best effort)."""
    link = path.parent / "latest"
    tmp = path.parent / f".latest.{os.getpid()}"
    try:
        if tmp.is_symlink():
            tmp.unlink()
        tmp.symlink_to(path.name)
        os.replace(tmp, link)
    except OSError:
        pass


def check_resumable(directory: Path, recorded: dict, now: dict, status: str | None, checkpoint: Path) -> None:
    """Refuse (ResumeError) a resume of a different scene, of an ended run, or without a checkpoint."""
    diff = sorted(k for k in set(now) | set(recorded) if now.get(k) != recorded.get(k))
    if diff:
        shown = ", ".join(f"{k}: {recorded.get(k)!r} recorded, {now.get(k)!r} given" for k in diff[:3])
        raise ResumeError(f"--resume {str(directory)!r}: the scene differs from the recorded run ({shown})")
    if status in FINISHED:
        raise ResumeError(f"--resume {str(directory)!r}: the run has already ended ({status}); nothing to resume")
    if not checkpoint.is_file():
        raise ResumeError(f"--resume {str(directory)!r}: no checkpoint to resume from")


def run_command(prog: str, args: object, start: Callable[[str, str | None], dict],
                bad_input: tuple[type[Exception], ...]) -> int:  # fmt: skip
    """The command line of a run: start(mode, directory) with mode new, overwrite (--overwrite) or resume
    (--resume DIR); one-line errors on stderr. Exit 0, 1 (blow-up, write failure), 2 (bad input: `bad_input`),
    130/143 (interrupted by SIGINT/SIGTERM, state saved)."""

    def fail(code: int, msg: str) -> int:
        print(f"{prog}: error: {msg}", file=sys.stderr)
        return code

    if hasattr(signal, "SIGXFSZ"):  # a file-size limit becomes a write error (EFBIG), not a silent kill
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resume, overwrite = getattr(args, "resume", None), getattr(args, "overwrite", False)
    if overwrite and resume:
        return fail(2, "give at most one of --overwrite and --resume")
    mode = "resume" if resume else "overwrite" if overwrite else "new"
    try:
        s = start(mode, resume if mode == "resume" else getattr(args, "out", None))
    except bad_input as exc:
        return fail(2, str(exc))
    except BlowUp as exc:
        return fail(1, str(exc))
    except OSError as exc:
        return fail(1, f"write failed: {write_failure(exc)}")
    for note in s.get("notes", []):
        print(f"  note: {note}")
    if s["status"] == "interrupted":
        print(f"{prog}: interrupted by {s['signal']}: state saved; continue with --resume", file=sys.stderr)
        return int(s["exit_status"])
    return 0


class Lifecycle:
    """Start, checkpoints and end of a run, mixed into a run class (summary, scene, dir, wall, last_checkpoint_wall,
    progress, loop, snapshot, checkpoint, restore, write_summary).

    Exactly one final status; every requested time not reached listed; the final state saved unless it blew up.
    """

    def execute(self, begin: Callable[[], None], stop: object, figures: bool) -> dict:
        """begin() (a new run's first outputs), the loop, the end; a blow-up ends as blown-up, a write error as
        failed, and both are raised again for the caller's exit status."""
        try:
            begin()
            status = self.loop(stop)
            extra = {"exit_status": stop.exit_status, "signal": stop.name} if status == "interrupted" else None
            self.progress.close()
            return self.finish(status, figures, extra)
        except BlowUp as exc:
            self.progress.close()
            if self.summary:
                self.finish("blown-up", figures, {"blow_up": self.blow_up_record(exc)})
            raise
        except OSError as exc:
            self.progress.close()
            mark_failed(self.summary, self.write_summary, exc)
            raise

    def resume(self, summary: dict) -> None:
        """Continue from the last checkpoint of a run whose summary this is."""
        self.summary = summary
        self.restore()
        self.summary["status"] = "running"
        self.summary.setdefault("resumed", []).append(provenance.now())

    def blow_up_record(self, exc: BlowUp) -> dict:
        """The summary's blow_up entry (and the state to save, if the run keeps one)."""
        return {"step": exc.step, "tau": exc.time, "message": str(exc)}

    def interval_done(self, tau: float, stop: object) -> bool:
        """After an output interval ending at tau: checkpoint when due (wall-clock or tau spacing); True to stop."""
        sc = self.scene
        due = self.wall - self.last_checkpoint_wall >= sc.checkpoint_every_s
        if sc.checkpoint_every_tau is not None:
            last = self.summary["checkpoints"]["last_tau"] or 0.0
            due |= math.floor(tau / sc.checkpoint_every_tau + 1e-9) > math.floor(last / sc.checkpoint_every_tau + 1e-9)
        if stop.requested:
            return True
        if due:
            self.checkpoint()
            self.write_summary()
        return False

    def cost(self) -> dict:
        """Summary entries on what the run cost."""
        raise NotImplementedError

    def make_figures(self) -> Iterable[Path]:
        """Write the run's figures; their paths."""
        raise NotImplementedError

    def finish(self, status: str, figures: bool, extra: dict | None = None) -> dict:
        s = self.summary
        done = [e.get("requested_tau") for e in s["snapshots"]]
        s["not_reached"] = [t for t in self.scene.snapshots if t not in done]
        s.update({"status": status, "finished": provenance.now(), **(extra or {}), **self.cost()})
        if status in FINISHED or status == "interrupted":
            self.snapshot("final" if status != "interrupted" else "interrupted")
            self.checkpoint()
        self.write_summary()
        if figures and status != "blown-up":
            s["figures"] = [str(p.relative_to(self.dir)) for p in self.make_figures()]
            self.write_summary()
        return s
